"""The O(N) test ``‖K_ρ + ζI‖ <= m`` of the platoon route
(hinf_tracking.directed._finite_horizon), against a dense SVD of the Toeplitz matrix
built here from its definition (``K_ij = ρ^{i-j-1}`` below the diagonal)."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hinf_tracking.directed._finite_horizon import toeplitz_bounded


def _norm(rho, zeta, n):
    i = np.arange(n)
    lag = np.subtract.outer(i, i)
    K = np.where(lag > 0, float(rho) ** np.maximum(lag - 1, 0).astype(float), 0.0)
    return float(np.linalg.svd(K + zeta * np.eye(n), compute_uv=False)[0])


_rho = st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 1.3), st.floats(0.95, 1.05))
_zeta = st.builds(complex, st.floats(-30, 30), st.floats(-30, 30))


@settings(max_examples=60, deadline=None)
@given(rho=_rho, zeta=_zeta, n=st.integers(1, 90), scale=st.sampled_from([0.0, 0.01, 1.0]))
def test_sound_and_sharp_against_the_dense_norm(rho, zeta, n, scale):
    zeta = zeta * scale
    ref = _norm(rho, zeta, n)
    if ref == 0.0:
        return
    assert not toeplitz_bounded(rho, zeta, ref * (1 - 1e-9), n)
    assert toeplitz_bounded(rho, zeta, ref * (1 + 1e-7), n)


@pytest.mark.parametrize("rho, n", [(1.1, 700), (1.04, 700), (0.999, 700), (0.3, 700)])
def test_long_toeplitz_matrices_whose_norm_is_far_from_one(rho, n):
    """ρ^N up to 1e29: the powers-of-two scaling keeps the test in the float range."""
    zeta = 0.7 - 0.2j
    ref = _norm(rho, zeta, n)
    assert not toeplitz_bounded(rho, zeta, ref * (1 - 1e-9), n)
    assert toeplitz_bounded(rho, zeta, ref * (1 + 1e-7), n)


def test_zeta_dominates():
    """|ζ| close to the norm: 1 - |βζ|² is small and is formed exactly."""
    rho, zeta, n = 0.78, -249.4 + 69.0j, 100
    ref = _norm(rho, zeta, n)
    assert toeplitz_bounded(rho, zeta, ref * (1 + 1e-6), n)
    assert not toeplitz_bounded(rho, zeta, ref * (1 - 1e-9), n)


def _log_first_column(rho, n):
    """log ‖K_ρ e_1‖ (the first column: 1, ρ, …, ρ^{n-2}), without overflow."""
    k = np.arange(n - 1)
    return 0.5 * np.logaddexp.reduce(2 * k * np.log(rho))


def test_beyond_the_float_range_of_a_dense_matrix():
    """‖K_ρ + ζI‖ near 1e171 (ρ = 1.04, 10⁴ steps).  Over ‖K_ρ e_1‖ the norm is
    the same at 600 and 900 steps to 15 digits (the matrix is the lower part of a
    rank-one matrix with geometric growth), so that ratio from a dense SVD
    predicts the norm at 10⁴: the test proves 1 + 1e-6 above it and refuses
    1 - 1e-6 below."""
    rho, zeta = 1.04, 0.5
    ratios = [np.log(_norm(rho, zeta, n)) - _log_first_column(rho, n) for n in (600, 900)]
    assert ratios[0] == pytest.approx(ratios[1], abs=1e-12)
    n = 10_000
    log_ref = ratios[1] + _log_first_column(rho, n)
    assert 390 < log_ref < 400                       # ≈ 1e171: beyond a dense Gram matrix
    assert toeplitz_bounded(rho, zeta, np.exp(log_ref) * (1 + 1e-6), n)
    assert not toeplitz_bounded(rho, zeta, np.exp(log_ref) * (1 - 1e-6), n)


@pytest.mark.parametrize("args", [(-0.1, 0.0, 1.0, 5), (0.5, 0.0, 0.0, 5),
                                  (0.5, 2.0, 1.0, 5), (np.nan, 0.0, 1.0, 5),
                                  (0.5, 0.0, np.inf, 5)])
def test_what_cannot_be_proven_is_refused(args):
    assert toeplitz_bounded(*args) is False


@pytest.mark.parametrize("rho, zeta, n", [(1e-6, 0.0, 20), (3e-5, 1e-6, 20), (1e-7, 0.0, 3)])
def test_sharp_for_small_rho_and_zeta(rho, zeta, n):
    """A review: the recursion's step as one fraction needed 1e-5 above the norm."""
    ref = _norm(rho, zeta, n)
    assert toeplitz_bounded(rho, zeta, ref * (1 + 1e-9), n)


def test_orders_below_one_are_refused_and_results_are_bools():
    assert toeplitz_bounded(0.5, 0.1, 1.0, 0) is False
    assert toeplitz_bounded(0.5, 0.1, 1.0, 1) is True
