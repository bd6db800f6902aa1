"""Design specs: parsing, defaults and the errors that name the key."""

import numpy as np
import pytest

import hinf_tracking as ht
from hinf_tracking.exceptions import SpecError
from hinf_tracking.spec import problem_from_spec

BASE = {
    "leader": {"A": ht.PAPER_LEADER_A.tolist(), "m0": 1},
    "followers": {"A": [[0.5]], "B_w": [[1.5]], "E": [[1.0]]},
    "graph": {"h": 0.2, "adjacency": ht.PAPER_ADJACENCY.tolist()},
    "performance": {"C_scale": 0.15},
}


def spec(**sections):
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in BASE.items()}
    for key, value in sections.items():
        out[key] = value
    return out


def test_adjacency_spec_is_the_paper_problem(paper):
    prob, opts = problem_from_spec(spec())
    np.testing.assert_allclose(prob.D_breve, paper.D_breve)
    np.testing.assert_allclose(prob.C, 0.15 * np.eye(3))
    assert opts.steps == 3000 and opts.disturbance == "paper" and opts.optimise
    np.testing.assert_array_equal(opts.theta0, np.ones(3))
    assert opts.gamma is None and opts.eps is None


def test_edges_are_mirrored_between_followers_only():
    graph = {"h": 0.2, "nodes": 4, "edges": [[0, 1, 2.0], [1, 2, 1.5], [2, 3]]}
    prob, _ = problem_from_spec(spec(graph=graph))
    A = prob.adjacency
    assert A[1, 0] == 2.0 and A[0, 1] == 0.0            # the leader only sends
    assert A[2, 1] == A[1, 2] == 1.5 and A[3, 2] == A[2, 3] == 1.0


def test_directed_edges_without_mirroring_are_refused():
    graph = {"h": 0.2, "nodes": 3, "edges": [[0, 1], [1, 2]], "undirected_followers": False}
    with pytest.raises(SpecError, match="graph.*undirected"):
        problem_from_spec(spec(graph=graph))


@pytest.mark.parametrize("section, value, key", [
    ("graph", {"h": 0.2, "nodes": 3, "edges": [[0, 5, 1.0]]}, "graph.edges"),
    ("graph", {"h": 0.2, "nodes": 3, "edges": "0-1"}, "graph.edges"),
    ("graph", {"h": 0.2}, "graph"),
    ("leader", {"A": [[1, 0], [0]], "m0": 1}, "leader.A"),
    ("leader", {"A": [[1.0]], "m0": True}, "leader.m0"),
    ("performance", {"C": [[1.0, 0.0]]}, "performance.C"),
    ("design", {"optimise": "yes"}, "design.optimise"),
    ("simulation", {"disturbance": "loud"}, "simulation.disturbance"),
    ("dt", -1, "dt"),
])
def test_errors_name_the_key(section, value, key):
    with pytest.raises(SpecError, match=key.replace(".", r"\.")):
        problem_from_spec(spec(**{section: value}))
