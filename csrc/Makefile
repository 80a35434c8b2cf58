# Builds the pure-C core on its own and runs its test driver.
#   make test       build and run tests/test_core with warnings as errors
#   make valgrind   the same driver under valgrind's memcheck
CC ?= cc
CFLAGS ?= -std=c11 -O3 -g -Wall -Wextra -Wconversion -Werror -ffp-contract=off -fno-math-errno
CORE = params.c closed_form.c fields.c directions.c rk.c coulomb.c batch.c

tests/test_core: tests/test_core.c $(CORE) wheelset.h ws_internal.h
	$(CC) $(CFLAGS) -pthread -I. -o $@ tests/test_core.c $(CORE) -lm

test: tests/test_core
	./tests/test_core

valgrind: tests/test_core
	valgrind --error-exitcode=1 --leak-check=full ./tests/test_core

clean:
	rm -f tests/test_core

.PHONY: test valgrind clean

# Every exported symbol of the core carries the ws_ prefix.
check-symbols: $(CORE) wheelset.h
	@tmp=$$(mktemp -d); \
	for f in $(CORE); do $(CC) $(CFLAGS) -I. -c $$f -o $$tmp/$${f%.c}.o || exit 1; done; \
	bad=$$(nm -g --defined-only $$tmp/*.o | awk 'NF==3 {print $$3}' | grep -v '^ws_'); \
	rm -rf $$tmp; \
	if [ -n "$$bad" ]; then echo "symbols without ws_ prefix: $$bad"; exit 1; fi; \
	echo "check-symbols: all exported symbols start with ws_"

.PHONY: check-symbols
