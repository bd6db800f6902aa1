"""The level-set test and bracket of the H∞ norm (hinf_tracking.lti.level_set).

Reference: SLICOT AB13DD through ``hinfnorm_abcd`` (another algorithm, another
implementation) and a frequency grid, over generated families in both time
domains: MIMO, a feedthrough, defective poles, FIR, non-normal matrices, poles
near the boundary, oversampled systems, and a diagonal similarity.
"""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from hinf_tracking.exceptions import NonFiniteError, NormComputationError, ParameterError
from hinf_tracking.lti.level_set import (MAX_WIDTH, level_set_bracket, level_set_crossings,
                                         sigma_max_function)
from hinf_tracking.lti.norms import hinfnorm_abcd

RTOL = 1e-6


def _random_stable(rng, n, m, p, discrete, radius):
    """A random realisation whose poles have modulus (real part) set by `radius`."""
    A = rng.standard_normal((n, n))
    if discrete:
        A *= radius / max(np.max(np.abs(np.linalg.eigvals(A))), 1e-12)
    else:
        A -= (np.max(np.linalg.eigvals(A).real) + radius) * np.eye(n)
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def _family(kind, rng, discrete):
    n, m, p = int(rng.integers(2, 7)), int(rng.integers(1, 4)), int(rng.integers(1, 4))
    D = np.zeros((p, m))
    if kind == "random":
        A, B, C = _random_stable(rng, n, m, p, discrete, 0.9 if discrete else 0.3)
    elif kind == "feedthrough":
        A, B, C = _random_stable(rng, n, m, p, discrete, 0.8 if discrete else 0.5)
        D = rng.standard_normal((p, m))
    elif kind == "defective":                  # one Jordan block
        pole = 0.5 if discrete else -0.5
        A = pole * np.eye(n) + np.diag(np.ones(n - 1), 1)
        B, C = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    elif kind == "fir":                        # a delay line (discrete), or a chain
        A = np.diag(np.ones(n - 1), -1) + (0 if discrete else -np.eye(n))
        B, C = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    elif kind.startswith("non-normal"):       # "non-normal-30": cond(T) up to 1e8
        A, B, C = _random_stable(rng, n, m, p, discrete, 0.7 if discrete else 0.4)
        size = 30.0 if kind.endswith("30") else 3.0
        T = np.eye(n) + size * np.triu(rng.standard_normal((n, n)), 1)
        A = T @ A @ np.linalg.inv(T)
        B, C = T @ B, C @ np.linalg.inv(T)
    elif kind == "oversampled":                # discrete: every pole near z = 1
        Ac, B, C = _random_stable(rng, n, m, p, False, 0.3)
        if discrete:
            h = float(10.0 ** -rng.integers(3, 7))
            A, B = scipy.linalg.expm(h * Ac), h * B
        else:
            A = Ac
    else:                                      # "resonant": a pole pair near the boundary
        r, w = (1 - 1e-3, 0.7) if discrete else (-1e-3, 2.0)
        rot = (r * np.array([[np.cos(w), -np.sin(w)], [np.sin(w), np.cos(w)]]) if discrete
               else np.array([[r, -w], [w, r]]))
        A = np.zeros((n + 2, n + 2))
        A[:2, :2] = rot
        A[2:, 2:], _, _ = _random_stable(rng, n, 1, 1, discrete, 0.5 if discrete else 1.0)
        A[:2, 2:] = rng.standard_normal((2, n))
        B, C = rng.standard_normal((n + 2, m)), rng.standard_normal((p, n + 2))
        D = np.zeros((p, m))
    return A, B, C, D


KINDS = ["random", "feedthrough", "defective", "fir", "non-normal", "resonant", "oversampled"]


def _grid_peak(A, B, C, D, dt):
    """The largest σ_max on a fine grid: a lower end independent of both."""
    sigma = sigma_max_function(A, B, C, D, dt)
    grid = np.linspace(0, np.pi, 801) if dt else np.geomspace(1e-4, 1e4, 801)
    return max(sigma(w) for w in grid)


PLAIN = ("random", "feedthrough", "resonant", "defective", "fir")


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(KINDS + ["non-normal-30"]), seed=st.integers(0, 2**31 - 1),
       discrete=st.booleans())
def test_bracket_holds_the_norm(kind, seed, discrete):
    A, B, C, D = _family(kind, np.random.default_rng(seed), discrete)
    dt = True if discrete else 0
    ref = hinfnorm_abcd(A, B, C, D, dt)[0]
    res = level_set_bracket(A, B, C, D, dt, rtol=RTOL)
    # AB13DD is exact to about 1e-10 on the plain families, not on cond(T) = 1e8
    # (test_ab13dd_is_low_on_an_ill_conditioned_realisation)
    if kind in PLAIN:
        assert res.lower <= ref * (1 + 1e-9)
        assert np.isfinite(res.upper), res
    known = max(ref if kind != "non-normal-30" else 0.0, _grid_peak(A, B, C, D, dt))
    if not np.isfinite(res.upper):
        return                     # unreliable: no upper end claimed, never a wrong one
    slack = 1e-5 if kind == "non-normal-30" else 1e-9     # σ_max to rounding: cond(T) eps
    assert known <= res.upper * (1 + slack)
    # at most widened to MAX_WIDTH; the random families stay at rtol
    assert res.upper <= res.lower * (1 + MAX_WIDTH) * (1 + 1e-15)
    if kind in ("random", "feedthrough"):
        assert res.upper <= res.lower * (1 + RTOL) * (1 + 1e-15)
    if np.isfinite(res.fpeak):                 # the lower end is σ_max at fpeak
        sigma = sigma_max_function(A, B, C, D, dt)
        assert sigma(res.fpeak) == pytest.approx(res.lower, rel=1e-9)


def test_ab13dd_is_low_on_an_ill_conditioned_realisation():
    # found by test_bracket_holds_the_norm: AB13DD gives 5.9443380 at 0.08776 rad,
    # where σ_max at 0.124244 rad is 5.9463344 (5.94633436911 with 60 digits,
    # mpmath): AB13DD is 3.4e-4 low; the bracket's lower end is not
    A, B, C, D = _family("non-normal-30", np.random.default_rng(697), True)
    ref = hinfnorm_abcd(A, B, C, D, True)[0]
    res = level_set_bracket(A, B, C, D, True)
    assert res.lower > ref * (1 + 1e-4)
    assert sigma_max_function(A, B, C, D, True)(0.12424410314196682) > ref * (1 + 1e-4)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), discrete=st.booleans(),
       scale=st.floats(-6, 6))
def test_a_diagonal_similarity_changes_nothing(seed, discrete, scale):
    A, B, C, D = _family("random", np.random.default_rng(seed), discrete)
    n = A.shape[0]
    T = np.diag(10.0 ** np.linspace(-scale / 2, scale / 2, n))
    Ti = np.diag(1.0 / np.diag(T))
    dt = True if discrete else 0
    one = level_set_bracket(A, B, C, D, dt)
    two = level_set_bracket(T @ A @ Ti, T @ B, C @ Ti, D, dt)
    assert np.isfinite(one.upper) and np.isfinite(two.upper)
    assert one.lower <= two.upper * (1 + 1e-9) and two.lower <= one.upper * (1 + 1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), discrete=st.booleans(), share=st.floats(0.3, 0.99))
def test_a_level_below_the_norm_has_crossings_where_it_is_a_singular_value(
        seed, discrete, share):
    A, B, C, D = _family("random", np.random.default_rng(seed), discrete)
    dt = True if discrete else 0
    ref = hinfnorm_abcd(A, B, C, D, dt)[0]
    sigma = sigma_max_function(A, B, C, D, dt)
    grid = np.linspace(0, np.pi, 801) if discrete else np.geomspace(1e-4, 1e4, 801)
    low = min(sigma(w) for w in grid)          # a level above it has crossings
    gamma = low + share * (ref - low)
    w = level_set_crossings(A, B, C, D, gamma, dt)
    assert w.size >= 1
    n = A.shape[0]
    for wk in w:
        z = np.exp(1j * wk) if discrete else 1j * wk
        sv = np.linalg.svd(C @ np.linalg.solve(z * np.eye(n) - A, B) + D, compute_uv=False)
        assert np.min(np.abs(sv - gamma)) <= 1e-6 * gamma
    # and a level above the norm has none
    assert level_set_crossings(A, B, C, D, ref * (1 + 1e-4), dt).size == 0


def test_sampling_period_scales_the_frequency():
    A, B, C, D = [[0.9]], [[1.0]], [[1.0]], [[0.0]]
    A = np.array([[0.5, 0.6], [-0.6, 0.5]])
    B, C, D = np.array([[1.0], [0.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1))
    one = level_set_bracket(A, B, C, D, True)
    ten = level_set_bracket(A, B, C, D, 0.1)
    assert ten.lower == pytest.approx(one.lower, rel=1e-12)
    assert ten.fpeak == pytest.approx(one.fpeak / 0.1, rel=1e-9)


def test_an_unstable_system_is_inf_and_a_zero_system_is_zero():
    res = level_set_bracket([[1.5]], [[1.0]], [[1.0]], [[0.0]], True)
    assert res.lower == res.upper == np.inf
    res = level_set_bracket([[0.5]], [[0.0]], [[1.0]], [[0.0]], True)
    assert res.lower == res.upper == 0.0


def test_bad_input_is_refused():
    with pytest.raises(NonFiniteError):
        level_set_bracket([[np.nan]], [[1.0]], [[1.0]], [[0.0]], True)
    with pytest.raises(ParameterError):
        level_set_bracket([[0.5]], [[1.0]], [[1.0]], [[0.0]], True, rtol=0.0)
    with pytest.raises(NormComputationError, match="not above"):
        level_set_crossings([[0.5]], [[1.0]], [[1.0]], [[2.0]], 1.0, True)


def test_a_sigma_that_breaks_down_claims_no_upper_end():
    A = np.array([[0.5, 0.6], [-0.6, 0.5]])
    B, C, D = np.array([[1.0], [0.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1))
    true = sigma_max_function(A, B, C, D, True)

    def sigma(w):              # exact at ω = 0 and π only; broken everywhere else
        return true(w) if w in (0.0, np.pi) else float("nan")

    res = level_set_bracket(A, B, C, D, True, sigma=sigma, check_stability=False)
    assert np.isinf(res.upper) and res.lower == max(true(0.0), true(np.pi))


def test_an_ill_conditioned_cluster_is_unreliable_not_wrong():
    # found by the property test: a 6-state realisation with cond(T) = 8e7 and a
    # peak at 5.6e-4 rad/s; rounding moved the four crossings to a real pair at
    # ±0.012, where a band-only test saw no crossing and called the level clear
    A, B, C, D = _family("non-normal-30", np.random.default_rng(0), False)
    ref = hinfnorm_abcd(A, B, C, D, 0)[0]
    res = level_set_bracket(A, B, C, D, 0)
    assert ref <= res.upper and res.lower <= ref * (1 + 1e-9)


def test_hinfnorm_is_not_low_where_ab13dd_is():
    import control as ct
    import hinf_tracking as ht

    A, B, C, D = _family("non-normal-30", np.random.default_rng(697), True)
    ab13dd = hinfnorm_abcd(A, B, C, D, True)[0]
    norm, fpeak = ht.hinfnorm(ct.ss(A, B, C, D, True))
    # σ_max at 0.124244 rad: 5.94633436911 (60 digits); the verified norm is at
    # least that, and is σ_max at its own frequency
    assert norm >= 5.9463343 > ab13dd * (1 + 1e-4)
    assert sigma_max_function(A, B, C, D, True)(fpeak) == pytest.approx(norm, rel=1e-12)


# -- cases found by a review (each once returned an upper end below a σ_max value) --

def _holds(A, B, C, D, dt, w):
    A, B, C, D = (np.atleast_2d(np.asarray(X)) for X in (A, B, C, D))
    res = level_set_bracket(A, B, C, D, dt)
    value = sigma_max_function(A, B, C, D, dt)(w)
    assert value <= res.upper * (1 + 1e-9), (res, value)
    return res


def test_a_pole_near_the_cayley_point_does_not_hide_a_crossing():
    # a slow pole at z = 1 - 1e-5 and the peak near θ = 2.5: with the pencil's
    # backward error as the model, the crossings were dropped (upper 58.774172
    # where σ_max(2.49996) = 58.774695)
    c, s = 0.99 * np.cos(2.5), 0.99 * np.sin(2.5)
    A = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1 - 1e-5]])
    _holds(A, [[1.0], [0.5], [1.0]], [[1.0, 0.3, 1e-5]], [[0.0]], True, 2.49996)


def test_a_level_just_above_the_feedthrough_does_not_hide_a_crossing():
    # the start at ‖D‖ = 1.1 (R tiny): upper 1.1000011 where σ_max(0.7952) = 1.2331
    _holds([[-0.2, 0.9], [0.5, 0.5]], [[-0.5], [0.1]], [[0.2, -0.6]], [[-1.1]], True, 0.7952)


def test_a_complex_system_is_not_made_real():
    # TB01ID dropped the imaginary parts: upper 3.11 where σ_max(-2.0) = 10
    A = np.array([[0.9 * np.exp(-2.0j)]])
    res = _holds(A, [[1.0]], [[1.0]], [[0.0]], True, -2.0)
    assert res.lower == pytest.approx(10.0, rel=1e-9)


def test_a_lower_end_without_its_frequency_and_an_infinite_value():
    A = np.array([[0.5, 0.6], [-0.6, 0.5]])
    B, C, D = np.array([[1.0], [0.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1))
    ref = hinfnorm_abcd(A, B, C, D, True)[0]
    res = level_set_bracket(A, B, C, D, True, lower=0.5)
    assert res.lower <= ref * (1 + 1e-9) <= res.upper * (1 + 2e-9)
    true = sigma_max_function(A, B, C, D, True)
    res = level_set_bracket(A, B, C, D, True, check_stability=False,
                            sigma=lambda w: true(w) if w == 0.0 else float("inf"))
    assert np.isinf(res.upper) and res.lower == pytest.approx(true(0.0))


def test_an_oversampled_system_keeps_its_crossings():
    # every pole near z = 1 (Euler, h = 1e-5): abs(abs(z) - 1) cannot resolve the
    # crossings from the circle, and the bracket claimed 0.131818 where σ_max
    # reaches 0.200234 (0.2002341899069388 with mpmath)
    h = 1e-5
    A = np.eye(2) + h * np.array([[-1.2, 1.4], [1.2, -1.8]])
    B, C, D = np.array([[0.0], [h]]), np.array([[-0.5, 0.6]]), np.zeros((1, 1))
    res = _holds(A, B, C, D, True, 6.852e-6)
    assert np.isfinite(res.upper)
    w = level_set_crossings(A, B, C, D, 0.15, True)    # a grid: ±1.637e-6, ±2.8166e-5
    assert np.any(np.abs(np.abs(w) - 2.8166e-5) < 1e-7) and np.any(np.abs(w) < 2e-6)
    d = 1e-5                                               # σ(0) = 1.5, σ(π) ≈ 1
    w = level_set_crossings([[1 - d]], [[np.sqrt(d / 2)]], [[np.sqrt(d / 2)]], [[1.0]], 1.3, True)
    assert w.size >= 1


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1e3, 1e6])
def test_the_answer_does_not_depend_on_the_gain_scale(scale):
    # the level is normalised: with C scaled by 1e4 the test was unreliable (inf)
    res = level_set_bracket([[0.5]], [[1.0]], [[scale]], [[0.0]], True)
    assert res.lower == pytest.approx(2.0 * scale, rel=1e-12)
    assert res.upper <= res.lower * (1 + 1e-6) * (1 + 1e-15)
