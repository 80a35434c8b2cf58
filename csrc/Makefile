SHELL := /bin/bash
# Builds the pure-C core on its own and runs its test driver.
#   make test       build and run tests/test_core with warnings as errors
#   make valgrind   the same driver under valgrind's memcheck
#   make check-symbols  the ws_ prefix and no static mutable state
#   make fuzz       the libFuzzer target on the corpus (needs clang)
#   make tsan       the driver under ThreadSanitizer (simulate_many's threads)
CC ?= cc
CFLAGS ?= -std=c11 -O3 -g -Wall -Wextra -Wconversion -Werror -ffp-contract=off -fno-math-errno
include sources.mk

tests/test_core: tests/test_core.c $(CORE) $(HEADERS)
	$(CC) $(CFLAGS) -pthread -I. -o $@ tests/test_core.c $(CORE) -lm

test: tests/test_core
	./tests/test_core

valgrind: tests/test_core
	valgrind --error-exitcode=1 --leak-check=full ./tests/test_core

# ThreadSanitizer: the driver (ws_simulate_many on two threads, and its
# interrupt flag) built without target_clones, whose ifunc resolver runs
# before TSan's runtime is ready
tests/test_core_tsan: tests/test_core.c $(CORE) $(HEADERS)
	$(CC) -std=c11 -O1 -g -Wall -Wextra -Werror -ffp-contract=off -fno-math-errno \
	    -fsanitize=thread -DWS_NO_CLONES -pthread -I. -o $@ tests/test_core.c $(CORE) -lm

tsan: tests/test_core_tsan
	TSAN_OPTIONS=halt_on_error=1 ./tests/test_core_tsan

clean:
	rm -f tests/test_core tests/test_core_tsan fuzz/fuzz_core

.PHONY: test valgrind tsan clean

# Every exported symbol of the core carries the ws_ prefix, and the core has
# no static mutable state (no symbol in .data, .bss or common).
check-symbols: $(CORE) wheelset.h
	@tmp=$$(mktemp -d); \
	for f in $(CORE); do $(CC) $(CFLAGS) -I. -c $$f -o $$tmp/$${f%.c}.o || exit 1; done; \
	bad=$$(nm -g --defined-only $$tmp/*.o | awk 'NF==3 {print $$3}' | grep -v '^ws_'); \
	mutable=$$(nm $$tmp/*.o | awk '$$2 ~ /^[bBdDcC]$$/ {print $$3}'); \
	rm -rf $$tmp; \
	if [ -n "$$bad" ]; then echo "symbols without ws_ prefix: $$bad"; exit 1; fi; \
	if [ -n "$$mutable" ]; then echo "static mutable state: $$mutable"; exit 1; fi; \
	echo "check-symbols: all exported symbols start with ws_; no static mutable state"

# libFuzzer target (needs clang): build, then run FUZZ_RUNS inputs from seed
# FUZZ_SEED (reproducible: the same inputs every time) with at most
# FUZZ_SECONDS, on a copy of the corpus kept in fuzz/corpus.  For open-ended
# fuzzing: make fuzz FUZZ_SEED=0 FUZZ_RUNS=-1 FUZZ_SECONDS=600
FUZZ_SECONDS ?= 180
FUZZ_RUNS ?= 8000
FUZZ_SEED ?= 1
fuzz: fuzz/fuzz_core.c $(CORE) wheelset.h
	clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -I. \
	    -o fuzz/fuzz_core fuzz/fuzz_core.c $(filter-out batch.c,$(CORE)) -lm
	@work=$$(mktemp -d); cp fuzz/corpus/* $$work/; \
	cd $$work && $(CURDIR)/fuzz/fuzz_core -max_total_time=$(FUZZ_SECONDS) -runs=$(FUZZ_RUNS) \
	    -seed=$(FUZZ_SEED) -rss_limit_mb=1024 \
	    -timeout=10 -print_final_stats=1 $$work 2>&1 | tail -12; status=$${PIPESTATUS[0]}; \
	rm -rf $$work; exit $$status

.PHONY: check-symbols fuzz
