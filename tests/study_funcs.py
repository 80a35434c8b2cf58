"""Module-level functions for the study tests (they must pickle to workers)."""
import numpy as np


def quadratic(a, b):
    return a * a + 10 * b


def several(a, b):
    return {"sum": a + b, "vec": np.array([a, b, a * b])}


def simulate_or_fail(v):
    """A Coulomb run that fails (max_steps) at v = 2, and a plain error at v = 3."""
    import wheelset as ws

    if v == 3.0:
        raise ArithmeticError("not this one")
    q = ws.Normalized(1.5, 3.0, 1.5, 1.6, 1.0, 1.0)
    tr = ws.simulate(q, [0.5, 0.3, 0.0, 0.96], 2.0, max_steps=3 if v == 2.0 else 10**7)
    return {"events": len(tr.events), "y_end": tr.z[-1, 3]}
