"""Numerical constants shared by several modules, each defined once here (private).

``EPS``
    The unit roundoff of float64 (``numpy.finfo(float).eps``).
``GAMMA_RTOL``
    The relative slack of every comparison of a computed H∞ norm with a level
    γ (a certificate's "norm < γ", a bisection's upper end, a bound's
    consistency check): ten times AB13DD's default relative accuracy, 1e-10.
"""

import numpy as np

__all__ = []  # private module

EPS = float(np.finfo(float).eps)
GAMMA_RTOL = 1e-9
