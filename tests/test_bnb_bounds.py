"""The validated box bounds of the gain branch and bound, against direct evaluation.

Every lower bound of :mod:`hinf_tracking.synthesis._bnb_bounds` claims
``σ_max(C (e^{jθ}I - Â + s_i F C̃)⁻¹ B̂ω) >= lb`` for *every* gain F of a box.
The reference is that σ_max computed directly (numpy solve and SVD) at the
box's vertices and at random gains inside it, over generated families: dense,
non-normal, defective (a Jordan block) and diagonally scaled leaders, one or
two measured outputs, one or more disturbance inputs, small and large boxes.
"""

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hinf_tracking.synthesis import _bnb_bounds as bnb
from hinf_tracking.synthesis import _bnb_polynomial as poly


def _leader(rng, kind, n):
    """A leader of the family `kind`, spectral radius near 1 (as tracking leaders are)."""
    if kind == "jordan":
        A = 0.95 * np.eye(n) + np.diag(np.ones(n - 1), 1)
    elif kind == "nonnormal":
        A = np.triu(rng.normal(size=(n, n)) * 3.0)
        np.fill_diagonal(A, rng.uniform(-1.0, 1.0, n))
    elif kind == "rotation":
        c, s = np.cos(0.3), np.sin(0.3)
        A = np.eye(n)
        A[:2, :2] = [[c, -s], [s, c]]
    else:
        A = rng.normal(size=(n, n))
        A /= max(np.max(np.abs(np.linalg.eigvals(A))), 1e-3)
    if kind == "scaled":
        d = 10.0 ** rng.uniform(-3, 3, n)
        A = A * d[:, None] / d[None, :]
    return A


def _case(seed, kind, n, m, w):
    rng = np.random.default_rng(seed)
    A = _leader(rng, kind, n)
    prob = SimpleNamespace(leader_A=A, C_tilde=rng.normal(size=(m, n)),
                           B_hat_w=rng.normal(size=(n, w)), C=rng.normal(size=(n, n)))
    s = rng.uniform(0.05, 1.95, 3)
    data = bnb.ModeData(prob, 1.0 - s)
    Fc = rng.normal(size=(n, m)) * 10.0 ** rng.uniform(-2, 0.5)
    delta = np.abs(rng.normal(size=(n, m))) * 10.0 ** rng.uniform(-4, 0.3)
    thetas = np.sort(rng.uniform(0.0, np.pi, 6))
    return rng, data, Fc, delta, thetas


def _gains(rng, Fc, delta, count=24):
    """The box's vertices (up to 16) and random gains inside it."""
    k = delta.size
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * k, indexing="ij")).reshape(k, -1).T
    signs = signs[rng.permutation(len(signs))[:16]]
    inside = rng.uniform(-1.0, 1.0, size=(count, k))
    for e in np.concatenate([signs, inside]):
        yield Fc + delta * e.reshape(delta.shape)


def _sigma(data, F, thetas):
    A = data.matrices(F)
    z = np.exp(1j * thetas)
    M = z[None, :, None, None] * np.eye(data.n) - A[:, None]
    T = data.C @ np.linalg.solve(M, np.broadcast_to(data.B, M.shape[:2] + data.B.shape))
    return np.linalg.svd(T, compute_uv=False)[..., 0]


def _check(data, Fc, delta, thetas, rng, bounds):
    mats = data.matrices(Fc)
    pieces = bnb._centre_pieces(data, mats, thetas)
    for lb in bounds(pieces, delta):
        for F in _gains(rng, Fc, delta):
            sigma = _sigma(data, F, thetas)
            ok = np.isfinite(sigma)
            assert np.all(sigma[ok] >= lb[ok] * (1.0 - 1e-9)), (np.max(lb - sigma), lb, sigma)


KINDS = st.sampled_from(["dense", "jordan", "nonnormal", "rotation", "scaled"])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=KINDS, n=st.integers(2, 4),
       w=st.integers(1, 2))
def test_vertex_and_woodbury_bounds_hold_on_the_whole_box_one_output(seed, kind, n, w):
    rng, data, Fc, delta, thetas = _case(seed, kind, n, 1, w)
    _check(data, Fc, delta, thetas, rng,
           lambda p, d: (bnb._bound(p, d), bnb._vertex_bound(p, d)))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=KINDS, n=st.integers(2, 4))
def test_woodbury_bound_holds_on_the_whole_box_two_outputs(seed, kind, n):
    rng, data, Fc, delta, thetas = _case(seed, kind, n, 2, 2)
    _check(data, Fc, delta, thetas, rng, lambda p, d: (bnb._bound(p, d),))


def test_frequency_bounds_take_the_larger_bound_and_it_is_tight_on_small_boxes():
    """On a small box the combined bound is within first order of the centre's value,
    and no gain of the box goes below it."""
    rng, data, Fc, delta, thetas = _case(7, "dense", 3, 1, 1)
    delta = np.full_like(delta, 1e-6)
    lb, top, gains = bnb.frequency_bounds(data, data.matrices(Fc), delta, thetas)
    assert np.all(lb <= top) and np.max(top - lb) < 1e-3 * np.max(top)
    assert gains.shape == (delta.size,) and np.all(gains >= np.max(lb) * (1 - 1e-12))
    for F in _gains(rng, Fc, delta):
        assert np.all(_sigma(data, F, thetas) >= lb * (1.0 - 1e-9))


def test_vertex_bound_settles_a_box_reaching_a_pole_on_the_circle():
    """A box whose gains put a pole on the unit circle at θ: the Woodbury bound's
    small-gain condition fails there, the ratio bound is large (|p| is small)."""
    A = np.array([[1.0, 1.0], [0.0, 1.0]])                 # double integrator leader
    prob = SimpleNamespace(leader_A=A, C_tilde=np.array([[1.0, 0.0]]),
                           B_hat_w=np.array([[0.0], [1.0]]), C=np.eye(2))
    data = bnb.ModeData(prob, np.array([0.0]))
    # F = [f1, f2]: poles of A - F C̃; f = [2 - 2 r cos φ, 1 - 2 r cos φ + r²] puts
    # them at r e^{±jφ}; a box around r = 1 straddles the circle
    phi = 0.4
    f_on = np.array([[2 - 2 * np.cos(phi)], [2 - 2 * np.cos(phi)]])
    delta = np.full((2, 1), 1e-3)
    thetas = np.array([phi])
    pieces = bnb._centre_pieces(data, data.matrices(f_on + 5e-4), thetas)
    wood, vert = bnb._bound(pieces, delta), bnb._vertex_bound(pieces, delta)
    assert vert[0, 0] > 10 * max(wood[0, 0], pieces["top"][0, 0] * 1e-3)
    rng = np.random.default_rng(3)
    for F in _gains(rng, f_on + 5e-4, delta):
        assert _sigma(data, F, thetas)[0, 0] >= vert[0, 0] * (1 - 1e-9)


def _unstable_everywhere(data, Fc, delta, rng):
    """Every sampled gain of the box (vertices and inside) leaves a mode not Schur stable."""
    for F in _gains(rng, Fc, delta):
        if np.max(np.abs(np.linalg.eigvals(data.matrices(F)))) < 1.0 - 1e-12:
            return False
    return True


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=KINDS, n=st.integers(2, 5))
def test_instability_proofs_hold_on_the_whole_box(seed, kind, n):
    """jury_unstable, schur_cohn_unstable and circle_unstable (m_y = 1 and 2) only say
    "unstable" for boxes without a Schur-stable gain, on boxes near the boundary."""
    rng, data, Fc, delta, _ = _case(seed, kind, n, 1, 1)
    mats = data.matrices(Fc)
    ev = np.linalg.eigvals(mats)
    claims = [poly.jury_unstable(data, Fc, delta), poly.schur_cohn_unstable(data, Fc, delta),
              bool(np.max(np.abs(ev)) > 1 and bnb.circle_unstable(data, mats, Fc, delta, ev))]
    if any(claims):
        assert _unstable_everywhere(data, Fc, delta, rng), claims
    rng2, data2, Fc2, delta2, _ = _case(seed, kind, n, 2, 1)
    mats2 = data2.matrices(Fc2)
    ev2 = np.linalg.eigvals(mats2)
    if np.max(np.abs(ev2)) > 1 and bnb.circle_unstable(data2, mats2, Fc2, delta2, ev2):
        assert _unstable_everywhere(data2, Fc2, delta2, rng2)


def test_schur_cohn_step_proves_a_box_where_two_poles_meet_outside_the_circle():
    """The paper's leader: near F1 = 0 one pole sits at z = 1 and another outside, and
    they meet and leave the real axis inside the box, so no circle around one pole
    separates them; the quadratic condition |c_2| <= c_0 fails on the whole box."""
    from hinf_tracking.core.examples import paper_example
    from hinf_tracking.analysis.family import unique_eigenvalues

    prob = paper_example()
    data = bnb.ModeData(prob, unique_eigenvalues(np.real(prob.eigenvalues))[0])
    Fc, delta = np.array([[0.003], [-0.1289], [0.3671]]), np.array([[0.003], [0.003], [0.0045]])
    mats = data.matrices(Fc)
    ev = np.linalg.eigvals(mats)
    assert not poly.jury_unstable(data, Fc, delta)
    assert not bnb.circle_unstable(data, mats, Fc, delta, ev)
    assert poly.schur_cohn_unstable(data, Fc, delta)
    assert _unstable_everywhere(data, Fc, delta, np.random.default_rng(0))
