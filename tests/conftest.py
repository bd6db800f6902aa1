"""Shared fixtures: canonical graphs and problems built on them.

Every graph here follows the package convention: node 0 is the leader and
``adjacency[i, j] > 0`` means node i receives from node j.
"""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import hinf_tracking as ht

# Deterministic property tests: the same examples on every run, so that a
# green CI run can be repeated exactly.
settings.register_profile("ci", derandomize=True, deadline=None, max_examples=40,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None, max_examples=100)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def path_adjacency(n_followers, weight=1.0, pin=1.0):
    """Leader -> follower 1 - follower 2 - ... (undirected follower path)."""
    N = n_followers + 1
    A = np.zeros((N, N))
    A[1, 0] = pin
    for i in range(1, N - 1):
        A[i, i + 1] = A[i + 1, i] = weight
    return A


def ring_adjacency(n_followers, weight=1.0, pin=1.0):
    """Followers on an undirected ring, follower 1 pinned to the leader."""
    A = path_adjacency(n_followers, weight, pin)
    if n_followers > 2:
        A[1, n_followers] = A[n_followers, 1] = weight
    return A


def star_adjacency(n_followers, pin=1.0):
    """Every follower hears the leader, and nobody else."""
    N = n_followers + 1
    A = np.zeros((N, N))
    A[1:, 0] = pin
    return A


@pytest.fixture
def paper():
    return ht.paper_example()


@pytest.fixture
def paper_F():
    return np.array(ht.PAPER_PRINTED["F"])


@pytest.fixture(params=["path", "ring", "star", "paper"])
def canonical_adjacency(request):
    if request.param == "paper":
        return np.array(ht.PAPER_ADJACENCY)
    return {"path": path_adjacency, "ring": ring_adjacency,
            "star": star_adjacency}[request.param](6)


def leader_problem(adjacency, h=0.2, **kw):
    """The paper's leader, sensing and performance output on another graph."""
    return ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], adjacency,
                              [[1.0]], 0.15 * np.eye(3), h=h, **kw)


# -- directed follower graphs (Theorem 1 does not apply) ---------------------------

def stacked_ab13dd(prob, F, tol=1e-12):
    """AB13DD on the dense stacked system (13), built here from its definition:
    the reference of every directed network-norm route."""
    from hinf_tracking.lti.norms import hinfnorm_abcd

    n1 = prob.n_followers
    D = prob.D_breve.toarray() if hasattr(prob.D_breve, "toarray") else prob.D_breve
    FC = F @ prob.C_tilde
    A = np.kron(np.eye(n1), prob.leader_A) - np.kron(np.eye(n1) - D, FC)
    B = np.kron(np.eye(n1), prob.B_hat_w)
    C = np.kron(np.eye(n1), prob.C)
    return hinfnorm_abcd(A, B, C, np.zeros((C.shape[0], B.shape[1])), prob.dt, tol)[0]


@pytest.fixture(params=["platoon", "ring", "random"])
def directed_problem(request):
    """The paper's leader on a canonical directed graph of 8 followers."""
    from hinf_tracking.directed import (directed_ring_adjacency, platoon_adjacency,
                                        random_directed_adjacency)

    adj = {"platoon": lambda: platoon_adjacency(8),
           "ring": lambda: directed_ring_adjacency(8, n_pins=2),
           "random": lambda: random_directed_adjacency(8, pinned_fraction=0.25, seed=3)}
    return ht.paper_example().replace(adjacency=adj[request.param](), require_undirected=False)
