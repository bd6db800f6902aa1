"""TrackingProblem: derived matrices and the input checks of the core issue."""

import numpy as np
import pytest

import hinf_tracking as ht
from hinf_tracking.exceptions import (DimensionError, HinfTrackingError, InputTypeError,
                                      NonFiniteError, ParameterError, SpanningTreeError)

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


# --- immutability ----------------------------------------------------------------
@pytest.mark.parametrize("name, value", [("h", 1.0), ("kappa", 5.0), ("D_breve", None),
                                         ("eigenvalues", None), ("new_attribute", 1)])
def test_attributes_are_read_only(paper, name, value):
    paper.eigenvalues                      # a cached value is read-only too
    with pytest.raises(AttributeError, match="immutable"):
        setattr(paper, name, value)
    with pytest.raises(AttributeError, match="immutable"):
        delattr(paper, "h")


def test_arrays_are_read_only_copies(paper):
    A = np.array(ht.PAPER_LEADER_A)
    prob = ht.TrackingProblem(A, 1, [[0.5]], [[1.5]], ht.PAPER_ADJACENCY, [[1.0]],
                              0.15 * np.eye(3), h=0.2)
    A[0, 0] = 7.0                          # the caller's array is not the problem's
    assert prob.leader_A[0, 0] == 1.0
    for arr in (prob.leader_A, prob.C_tilde, prob.D_breve, prob.eigenvalues, prob.pinning):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0.0


@pytest.mark.parametrize("changes", [{"h": 1.0}, {"h": 0.05},
                                     {"adjacency": np.where(ht.PAPER_ADJACENCY > 0, 1.0, 0.0)},
                                     {"C": np.eye(3)}, {"dt": 0.1}])
def test_replace_equals_a_fresh_problem(paper, changes):
    args = dict(leader_A=ht.PAPER_LEADER_A, m0=1, follower_A=[[0.5]], B_w=[[1.5]],
                adjacency=ht.PAPER_ADJACENCY, E=[[1.0]], C=0.15 * np.eye(3), h=0.2)
    paper.eigenvalues, paper.lambda0      # cached on the old problem: must not leak
    new = paper.replace(**changes)
    fresh = ht.TrackingProblem(**{**args, **changes})
    assert new is not paper
    assert new.kappa == fresh.kappa and new.kappa0 == fresh.kappa0
    np.testing.assert_array_equal(new.D_breve, fresh.D_breve)
    np.testing.assert_array_equal(new.eigenvalues, fresh.eigenvalues)
    assert new.lambda0 == fresh.lambda0 and new.dt == fresh.dt
    assert paper.h == 0.2                  # the original is unchanged


def test_replace_rechecks_and_refuses_unknown_keys(paper):
    with pytest.raises(ParameterError, match="h"):
        paper.replace(h=-1.0)
    bad = np.array(ht.PAPER_ADJACENCY)
    bad[1, 0] = bad[3, 0] = 0.0            # nobody hears the leader
    with pytest.raises(SpanningTreeError):
        paper.replace(adjacency=bad)
    with pytest.raises(TypeError, match="kappa"):
        paper.replace(kappa=4.0)           # derived quantities are not inputs
