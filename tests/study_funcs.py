"""Module-level functions for the study tests (they must pickle to workers)."""
import numpy as np


def quadratic(a, b):
    return a * a + 10 * b


def several(a, b):
    return {"sum": a + b, "vec": np.array([a, b, a * b])}
