"""Exact rational matrix arithmetic on float data (private; the proofs of the bounds).

Every float is a rational, so products and sums of float matrices can be
formed exactly with :class:`fractions.Fraction` and rounded once at the end.
The bounds use it where floating point would decide a proof by cancellation:
the characteristic polynomial of the branch and bound
(:mod:`._bnb_polynomial`) and the Markov parameters of the single-mode and
two-mode Markov bounds (:mod:`._bound_system`).  Matrices are lists of rows.
"""

from fractions import Fraction

import numpy as np

__all__ = []  # private module


def fractions(A):
    """A 2-D float array as a list of rows of Fractions (exact)."""
    return [[Fraction(float(x)) for x in row] for row in np.atleast_2d(np.asarray(A, float))]


def product(X, Y):
    """The exact product of two matrices of Fractions."""
    cols = list(zip(*Y))
    return [[sum((a * b for a, b in zip(row, col) if a and b), Fraction(0)) for col in cols]
            for row in X]


def rounded(X):
    """Fractions (a vector or a list of rows) as a float array, each entry rounded once."""
    if X and isinstance(X[0], list):
        return np.array([[float(x) for x in row] for row in X])
    return np.array([float(x) for x in X])
