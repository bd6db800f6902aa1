"""TrackingProblem: derived matrices and the input checks of the core issue."""

import numpy as np
import pytest

import hinf_tracking as ht
from hinf_tracking.exceptions import (DimensionError, HinfTrackingError, InputTypeError,
                                      NonFiniteError, ParameterError)

from conftest import path_adjacency

GOOD = dict(leader_A=np.eye(4), m0=2, follower_A=np.eye(2), B_w=np.ones((2, 1)),
            adjacency=path_adjacency(3), E=np.array([[1.0, 0.0]]), C=np.eye(4), h=0.3)


def make(**over):
    kw = dict(GOOD)
    kw.update(over)
    return ht.TrackingProblem(**kw)


def test_derived_matrices():
    prob = make()
    assert (prob.n, prob.m0, prob.N, prob.m_y, prob.m_w, prob.p) == (2, 2, 4, 1, 1, 4)
    np.testing.assert_array_equal(prob.C_tilde, [[0, 0, 1, 0]])
    np.testing.assert_array_equal(prob.B_hat_w, [[0], [0], [1], [1]])
    np.testing.assert_array_equal(prob.block(2, 2), np.eye(2))


def test_paper_example_shapes(paper):
    np.testing.assert_array_equal(paper.C_tilde, [[0, 0, 1]])
    np.testing.assert_array_equal(paper.B_hat_w, [[0], [0], [1.5]])
    assert paper.is_detectable


def test_detectability_pbh():
    # leader (1, 1) blocks decoupled: θ1 unstable and never seen through θ2
    prob = make(leader_A=np.diag([1.2, 1.0, 0.5, 0.5]))
    assert not prob.is_detectable
    A = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [1.0, 0, 0.5, 0], [0, 1.0, 0, 0.5]])
    assert make(leader_A=A, E=np.eye(2)).is_detectable


@pytest.mark.parametrize("over, exc, text", [
    (dict(leader_A=np.ones((4, 3))), DimensionError, "leader_A must be square"),
    (dict(m0=3), DimensionError, "m0 must divide"),
    (dict(m0=0), ParameterError, "m0 must be a positive integer"),
    (dict(m0=2.0), InputTypeError, "m0 must be a positive integer"),
    (dict(follower_A=np.eye(3)), DimensionError, r"follower_A must have shape \(2, 2\)"),
    (dict(B_w=np.ones((3, 1))), DimensionError, r"B_w must have shape \(2, any\)"),
    (dict(E=np.ones((1, 3))), DimensionError, r"E must have shape \(any, 2\)"),
    (dict(C=np.ones((2, 3))), DimensionError, r"C must have shape \(any, 4\)"),
    (dict(C=np.full((4, 4), np.inf)), NonFiniteError, "C must be finite"),
    (dict(leader_A=np.array([[np.nan, 0, 0, 0]] * 4)), NonFiniteError, "leader_A"),
    (dict(h=0.0), ParameterError, "h must be > 0"),
    (dict(h=-1.0), ParameterError, "h must be > 0"),
    (dict(h=np.nan), NonFiniteError, "h must be finite"),
    (dict(h="0.2"), InputTypeError, "h must be a positive real"),
    (dict(dt=0), ParameterError, "dt must be True"),
    (dict(E="abc"), InputTypeError, "E must be a real numeric array"),
    (dict(require_undirected="yes"), InputTypeError, "require_undirected"),
])
def test_bad_input_is_our_error(over, exc, text):
    with pytest.raises(exc, match=text) as info:
        make(**over)
    assert isinstance(info.value, HinfTrackingError)
    assert isinstance(info.value, (ValueError, TypeError))


def test_gain_shape_checked(paper):
    with pytest.raises(DimensionError, match=r"F must have shape \(3, 1\), got \(1, 3\)"):
        ht.decoupled_modes(paper, np.ones((1, 3)))
    with pytest.raises(DimensionError, match="F"):
        ht.NetworkClosedLoop(paper, np.ones((2, 1)))


def test_repr(paper):
    assert "N=5" in repr(paper) and "undirected" in repr(paper)
