"""The LMIs of the designs, written once and evaluated two ways.

Each LMI's block layout is written once, in a function that takes the matrix
algebra as arguments; it is evaluated with PICOS expressions to *solve* it and
with numpy arrays to *check* a solution (the certificate).  So the matrix that
is verified is exactly the matrix that was solved, and the check runs on
plain floating point, independently of the solver.

Theorem 2 (eqs. (16)-(17) of the paper, as printed; μ = 1/γ²)::

    [ -P            PÂ - VC̃               PB̂ω   V   ]
    [ (PÂ - VC̃)ᵀ   -P + μCᵀC + ελ0²C̃ᵀC̃   0     0   ]  ≺ 0,    [ I   C  ]
    [ B̂ωᵀP          0                     -I    0   ]          [ Cᵀ γ²P ] ≻ 0
    [ Vᵀ            0                     0    -εI  ]

and (17) is equivalent to ``P - μ CᵀC ≻ 0``.  The LMI is jointly linear in
(P, V, ε, μ): minimising γ is one SDP in μ, but see :mod:`.synthesis` for why
it is solved by bisection.

Spectrum design (the extended discrete-time bounded-real lemma of de Oliveira,
Geromel and Bernussou [1]_, one LMI per eigenvalue λ_i with its own Lyapunov
matrix P_i and a common slack G; W = G F)::

    [ G + Gᵀ - P_i   GÂ - (1-λ_i)WC̃   GB̂ω   0  ]
    [ *              P_i              0     Cᵀ ]  ≻ 0.
    [ *              *                γI    0  ]
    [ *              *                *     γI ]

If it holds, ``G P_i⁻¹ Gᵀ ⪰ G + Gᵀ - P_i`` (expand ``(G - P_i) P_i⁻¹ (G - P_i)ᵀ
⪰ 0``), G is invertible, and the congruence ``diag(G⁻¹, I, I, I)`` gives the
standard bounded-real LMI of mode i with ``F = G⁻¹W``: every mode is stable
with ``‖T_i‖∞ < γ``.  Theorem 2's solution (P, V) at level γ gives a solution
of these LMIs at the same γ (``P_i = G = γP``, ``W = γV``), so the spectrum
design is never more conservative than Theorem 2.  :func:`spectrum_lmi` uses
the equivalent form divided by γ (variables ``P_i/γ``, ``G/γ``, ``W/γ``), in
which Theorem 2's solution maps to ``P_i = G = P``, ``W = V``: the same bound
``p_max`` applies to both designs, and large γ does not inflate the variables.

References
----------
.. [1] M. C. de Oliveira, J. C. Geromel and J. Bernussou, "Extended H2 and H∞
   norm characterizations and controller parametrizations for discrete-time
   systems", Int. J. Control 75(9), 666-679, 2002.
"""

import numpy as np

__all__ = ["NUMPY", "picos_algebra", "theorem2_lmis", "spectrum_lmi",
           "max_eig", "min_eig"]


class _Algebra:
    """Matrix operations of one back end (numpy or PICOS)."""

    def __init__(self, mul, block, const, transpose):
        self.mul = mul
        self.block = block
        self.const = const
        self.T = transpose

    def zeros(self, r, c):
        return self.const(np.zeros((r, c)))

    def eye(self, k):
        return self.const(np.eye(k))


NUMPY = _Algebra(mul=lambda a, b: np.asarray(a) @ np.asarray(b), block=np.block,
                 const=np.asarray, transpose=lambda a: np.asarray(a).T)


def picos_algebra():
    """The PICOS algebra (PICOS imported at call time)."""
    import picos as pc

    def block(rows):
        return pc.block([[pc.Constant(x) if isinstance(x, np.ndarray) else x
                          for x in row] for row in rows])

    return _Algebra(mul=lambda a, b: a * b, block=block, const=pc.Constant,
                    transpose=lambda a: a.T)


def theorem2_lmis(alg, prob, P, V, eps, mu, gamma_sq):
    """The matrices of (16) (must be ≺ 0) and (17) (must be ≻ 0).

    ``mu`` is 1/γ² and ``gamma_sq`` is γ²; pass both (one may be a variable
    only through ``mu``, since (17) is then used in the form ``P - μCᵀC``).
    When ``gamma_sq`` is None, the second matrix returned is ``P - μ CᵀC``.
    """
    n, my, mw = prob.order, prob.m_y, prob.m_w
    Ah, Ct, Bw, C = (alg.const(x) for x in (prob.leader_A, prob.C_tilde,
                                              prob.B_hat_w, prob.C))
    CtC = alg.const(prob.C.T @ prob.C)
    CtCt = alg.const(prob.C_tilde.T @ prob.C_tilde)
    lam0sq = prob.lambda0 ** 2
    PA_VC = alg.mul(P, Ah) - alg.mul(V, Ct)
    PB = alg.mul(P, Bw)
    Z = alg.zeros
    lmi16 = alg.block([
        [-P, PA_VC, PB, V],
        [alg.T(PA_VC), -P + mu * CtC + (eps * lam0sq) * CtCt, Z(n, mw), Z(n, my)],
        [alg.T(PB), Z(mw, n), -alg.eye(mw), Z(mw, my)],
        [alg.T(V), Z(my, n), Z(my, mw), -eps * alg.eye(my)],
    ])
    if gamma_sq is None:
        lmi17 = P - mu * CtC
    else:
        lmi17 = alg.block([[alg.eye(prob.p), C], [alg.T(C), gamma_sq * P]])
    return lmi16, lmi17


def spectrum_lmi(alg, prob, G, W, Pi, lam, gamma):
    """The extended bounded-real matrix of one mode (must be ≻ 0).

    Written in the scaled variables of the module docstring divided by γ
    (``G/γ, W/γ, P_i/γ`` renamed G, W, P_i), so that γ enters only as 1/γ in
    front of C and the variables keep the scale of Theorem 2's P whatever γ
    is: ``[[G+Gᵀ-P_i, GA_i, GB̂ω, 0], [*, P_i, 0, Cᵀ/γ], [*, 0, I, 0],
    [0, C/γ, 0, I]] ≻ 0``.  F = G⁻¹W is unchanged by the scaling.
    """
    n, mw, p = prob.order, prob.m_w, prob.p
    Ah, Ct, Bw = (alg.const(x) for x in (prob.leader_A, prob.C_tilde, prob.B_hat_w))
    Cg = alg.const(prob.C / gamma)
    GA = alg.mul(G, Ah) - (1.0 - lam) * alg.mul(W, Ct)
    GB = alg.mul(G, Bw)
    Z = alg.zeros
    return alg.block([
        [G + alg.T(G) - Pi, GA, GB, Z(n, p)],
        [alg.T(GA), Pi, Z(n, mw), alg.T(Cg)],
        [alg.T(GB), Z(mw, n), alg.eye(mw), Z(mw, p)],
        [Z(p, n), Cg, Z(p, mw), alg.eye(p)],
    ])


def _sym(M):
    M = np.asarray(M, dtype=float)
    return 0.5 * (M + M.T)


def max_eig(M):
    """Largest eigenvalue of the symmetric part of M."""
    return float(np.linalg.eigvalsh(_sym(M))[-1])


def min_eig(M):
    """Smallest eigenvalue of the symmetric part of M."""
    return float(np.linalg.eigvalsh(_sym(M))[0])
