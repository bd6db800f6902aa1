"""The LMI layouts: the PICOS matrix that is solved equals the numpy matrix
that is checked, entry by entry, at the same point."""

import numpy as np
import picos as pc

from hinf_tracking import lmi


def _random_point(prob, rng):
    n, my = prob.order, prob.m_y
    P = rng.standard_normal((n, n))
    return P @ P.T + np.eye(n), rng.standard_normal((n, my))


def test_theorem2_backends_agree(paper):
    rng = np.random.default_rng(3)
    Pv, Vv = _random_point(paper, rng)
    P = pc.SymmetricVariable("P", paper.order)
    V = pc.RealVariable("V", (paper.order, paper.m_y))
    e = pc.RealVariable("e")
    P.value, V.value, e.value = Pv, Vv, 0.3
    gamma = 0.8
    for gsq in (gamma**2, None):
        sym = lmi.theorem2_lmis(lmi.picos_algebra(), paper, P, V, e, 1 / gamma**2, gsq)
        num = lmi.theorem2_lmis(lmi.NUMPY, paper, Pv, Vv, 0.3, 1 / gamma**2, gsq)
        for s, m in zip(sym, num):
            np.testing.assert_allclose(np.array(s.value), m, atol=1e-12)
    m16 = num[0]
    np.testing.assert_allclose(m16, m16.T, atol=1e-12)


def test_spectrum_backends_agree(paper):
    rng = np.random.default_rng(4)
    n = paper.order
    Gv, Wv = rng.standard_normal((n, n)), rng.standard_normal((n, paper.m_y))
    Piv, _ = _random_point(paper, rng)
    G = pc.RealVariable("G", (n, n))
    W = pc.RealVariable("W", (n, paper.m_y))
    Pi = pc.SymmetricVariable("Pi", n)
    G.value, W.value, Pi.value = Gv, Wv, Piv
    for lam in paper.eigenvalues:
        sym = lmi.spectrum_lmi(lmi.picos_algebra(), paper, G, W, Pi, float(lam), 0.7)
        num = lmi.spectrum_lmi(lmi.NUMPY, paper, Gv, Wv, Piv, float(lam), 0.7)
        np.testing.assert_allclose(np.array(sym.value), num, atol=1e-12)
        np.testing.assert_allclose(num, num.T, atol=1e-12)
