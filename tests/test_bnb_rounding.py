"""The branch and bound's proofs at rounding level (cases found by a review).

Each case is built so that floating point cancels: a large or non-normal
leader with a pole just inside the unit circle, a gain that cancels a large
leader, two poles 1e-16 apart.  The reference is 60-digit mpmath: the
spectral radius for the instability proofs, σ_max for the lower bounds.  A
proof may say nothing on these cases; it must not say something false.
"""

from types import SimpleNamespace

import mpmath as mp
import numpy as np
import pytest

from hinf_tracking.synthesis import _bnb_bounds as bnb
from hinf_tracking.synthesis import _bnb_polynomial as poly


def _data(A, Ct, B, C, lams):
    A = np.asarray(A, float)
    prob = SimpleNamespace(leader_A=A, C_tilde=np.atleast_2d(np.asarray(Ct, float)),
                           B_hat_w=np.asarray(B, float).reshape(len(A), -1),
                           C=np.atleast_2d(np.asarray(C, float)))
    return bnb.ModeData(prob, np.asarray(lams, float))


def _mp_matrix(data, F, i):
    A, Ct = mp.matrix(data.A.tolist()), mp.matrix(data.Ct.tolist())
    return A - mp.mpf(float(data.s[i])) * mp.matrix(np.asarray(F, float).tolist()) * Ct


def _mp_radius(data, F, i):
    with mp.workdps(60):
        return float(max(abs(e) for e in mp.eig(_mp_matrix(data, F, i), left=False,
                                                  right=False)))


def _mp_sigma(data, F, i, theta):
    with mp.workdps(60):
        M = mp.exp(1j * mp.mpf(float(theta))) * mp.eye(data.n) - _mp_matrix(data, F, i)
        T = mp.matrix(data.C.tolist()) * mp.lu_solve(M, mp.matrix(data.B.tolist()))
        return float(max(abs(x) for x in mp.svd_c(T, compute_uv=False)))


def _claims(data, Fc, delta):
    mats = data.matrices(Fc)
    ev = np.linalg.eigvals(mats)
    return {"jury": poly.jury_unstable(data, Fc, delta),
            "schur": poly.schur_cohn_unstable(data, Fc, delta),
            "circle": bool(np.max(np.abs(ev)) > 1
                           and bnb.circle_unstable(data, mats, Fc, delta, ev))}


def _nonnormal_leader(n, size, seed, eig):
    rng = np.random.default_rng(seed)
    T = np.triu(rng.normal(size=(n, n)) * size, 1) + np.diag(eig)
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return Q @ T @ Q.T, rng


@pytest.mark.parametrize("size", [1e3, 3e3])
def test_instability_proofs_on_nonnormal_leaders_with_a_pole_just_inside(size):
    """Float Faddeev–LeVerrier coefficients erred by 1e-10 here, and the Jury, the
    Schur–Cohn and the circle tests called Schur-stable leaders unstable."""
    for seed in range(3):
        for e in np.geomspace(1e-2, 1e-7, 11):
            A, rng = _nonnormal_leader(4, size, seed, [1 - e, 0.5, -0.3, 0.2])
            data = _data(A, rng.normal(size=(1, 4)), rng.normal(size=(4, 1)), np.eye(4), [0.2])
            F, delta = np.zeros((4, 1)), np.full((4, 1), 1e-16)
            claims = _claims(data, F, delta)
            if any(claims.values()):
                assert _mp_radius(data, F, 0) >= 1.0, (seed, e, claims)


def test_circle_proof_with_a_gain_that_cancels_a_large_leader():
    """diag(1e4, 2e4) with F_c placing the poles at 1 - e and 0.5: Pc cancels from 1e8 to 1."""
    data = _data(np.diag([1e4, 2e4]), [[1.0, 1.0]], [[1.0], [1.0]], np.eye(2), [0.2])
    for e in np.geomspace(1e-6, 1e-12, 13):
        with mp.workdps(80):                       # F with det(zI - A + sFC̃) = (z-1+e)(z-0.5)
            a1, a2, s = mp.mpf(1e4), mp.mpf(2e4), mp.mpf(float(data.s[0]))
            # det = z² - (a1 + a2 - s(F1 + F2)) z + a1 a2 - s(a2 F1 + a1 F2)
            t1, t2 = (1 - mp.mpf(e)) + mp.mpf(0.5), (1 - mp.mpf(e)) * mp.mpf(0.5)
            F = mp.lu_solve(mp.matrix([[s, s], [s * a2, s * a1]]),
                            mp.matrix([a1 + a2 - t1, a1 * a2 - t2]))
            Fc = np.array([[float(F[0])], [float(F[1])]])
        claims = _claims(data, Fc, np.full((2, 1), 1e-300))
        if any(claims.values()):
            assert _mp_radius(data, Fc, 0) >= 1.0, (e, claims)


def test_resolvent_circle_proof_with_a_gain_that_cancels_a_large_leader():
    """m_y = 2, C̃ = I: A_i(F_c) is a rotation of diag(1 - x, 0.5) computed from a leader
    of norm 1e4; the slack was taken after the cancellation."""
    rng = np.random.default_rng(0)
    for _ in range(60):
        A = rng.normal(size=(2, 2)) * 1e4
        data = _data(A, np.eye(2), [[1.0], [1.0]], np.eye(2), [rng.uniform(-0.5, 0.5)])
        x, th = 10 ** rng.uniform(-13, -11), rng.uniform(0, np.pi)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        with mp.workdps(50):
            target = mp.matrix(R.tolist()) * mp.diag([1 - mp.mpf(x), mp.mpf(0.5)]) \
                * mp.matrix(R.T.tolist())
            Fm = (mp.matrix(A.tolist()) - target) / mp.mpf(float(data.s[0]))
            Fc = np.array([[float(Fm[i, j]) for j in range(2)] for i in range(2)])
        mats = data.matrices(Fc)
        ev = np.linalg.eigvals(mats)
        if np.max(np.abs(ev)) > 1 and bnb.circle_unstable(data, mats, Fc,
                                                          np.full((2, 2), 1e-300), ev):
            assert _mp_radius(data, Fc, 0) >= 1.0


def test_frequency_bounds_with_a_pole_at_rounding_distance_from_the_circle():
    """n = 1, A = 1: the pole 1 - s F_c is 1e-16..1e-13 inside; cond(M) = 1 hid the
    rounding of M = z - (A - s F_c), and the bounds were 15 % above σ_max."""
    data = _data([[1.0]], [[1.0]], [[1.0]], [[1.0]], [0.3])
    thetas, delta = np.array([0.0]), np.array([[1e-30]])
    for k in range(1, 200, 9):
        Fc = np.array([[k * 1.37e-16]])
        lb = bnb.frequency_bounds(data, data.matrices(Fc), delta, thetas)[0]
        with mp.workdps(50):
            true = float(1 / (mp.mpf(float(data.s[0])) * mp.mpf(float(Fc[0, 0]))))
        assert lb[0, 0] <= true * (1 + 1e-12)


def test_frequency_bounds_with_two_poles_at_rounding_distance():
    """Two poles 1e-16 apart with cancelling residues: |C X B| is 1e-10 where
    |C||X||B| is 1e3, and the allowance relative to σ was too small."""
    for k in range(1, 40, 3):
        A = np.diag([0.999, 0.999 + k * 2.0 ** -54])
        data = _data(A, [[1.0, 0.0]], [[1.0], [-1.0]], [[1.0, 1.0]], [0.5])
        Fc, delta, thetas = np.zeros((2, 1)), np.full((2, 1), 1e-30), np.array([0.0, 1e-3])
        lb = bnb.frequency_bounds(data, data.matrices(Fc), delta, thetas)[0]
        for q, theta in enumerate(thetas):
            assert lb[0, q] <= _mp_sigma(data, Fc, 0, theta) * (1 + 1e-12)


def test_exact_characteristic_polynomial():
    """charpoly_data is exact: against mpmath's determinant-free recursion at 80 digits."""
    A, rng = _nonnormal_leader(4, 3e3, 1, [0.99, 0.5, -0.3, 0.2])
    data = _data(A, rng.normal(size=(1, 4)), rng.normal(size=(4, 1)), np.eye(4), [0.2])
    coef = data.charpoly[0]
    with mp.workdps(80):
        ref = mp.matrix(A.tolist())
        N, c = mp.eye(4), [mp.mpf(1)]
        for k in range(1, 5):
            AN = ref * N
            c.append(-sum(AN[j, j] for j in range(4)) / k)
            N = AN + c[-1] * mp.eye(4)
        assert all(abs(mp.mpf(float(a)) - b) <= 1e-15 * max(1, abs(b)) for a, b in zip(coef, c))
