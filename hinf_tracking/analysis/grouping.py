"""Grouping eigenvalues that are equal to rounding: the one owner of "distinct modes".

Theorem 1's modes, the switching and directed stability checks and the
branch and bound all loop over the *distinct* eigenvalues of D̆; this module
decides which eigenvalues count as one.
"""

import numpy as np

from .._validation import as_nonneg_float, as_vector

__all__ = ["unique_eigenvalues"]


def unique_eigenvalues(eigenvalues, rtol=1e-12):
    """Group eigenvalues equal within ``rtol * max(1, |λ|)``.

    Parameters
    ----------
    eigenvalues : array_like, 1-D
        Finite, real or complex.
    rtol : float, optional
        Relative grouping tolerance, ``>= 0``.

    Returns
    -------
    unique : ndarray
        One representative per group, sorted (by real, then imaginary part).
    inverse : ndarray of int
        ``unique[inverse] ≈ eigenvalues``.

    Examples
    --------
    >>> from hinf_tracking.analysis.grouping import unique_eigenvalues
    >>> u, inv = unique_eigenvalues([0.5, 0.2, 0.5 + 1e-15])
    >>> u.tolist(), inv.tolist()
    ([0.2, 0.5], [1, 0, 1])
    """
    ev = as_vector(eigenvalues, "eigenvalues", allow_complex=True, allow_empty=True)
    rtol = as_nonneg_float(rtol, "rtol")
    if ev.size == 0:
        return ev, np.zeros(0, dtype=int)
    order = np.lexsort((np.imag(ev), np.real(ev)))
    sorted_ev = ev[order]
    gaps = np.abs(np.diff(sorted_ev))
    scale = rtol * np.maximum(1.0, np.abs(sorted_ev[1:]))
    new_group = np.concatenate([[True], gaps > scale])
    group_id = np.cumsum(new_group) - 1
    unique = sorted_ev[new_group]
    inverse = np.empty(ev.size, dtype=int)
    inverse[order] = group_id
    return unique, inverse
