"""Design specs: a user's problem as a TOML or JSON file.

Schema (keys in ``[brackets]`` are tables; see ``examples/ring6.toml``)::

    dt = true                       # optional: true or a sampling period (s)

    [leader]
    A  = [[...], ...]               # required: Â, order n*m0
    m0 = 1                          # required: follower order / block size

    [followers]
    A   = [[...]]                   # required: follower A, m0 x m0
    B_w = [[...]]                   # required: m0 x m_w
    E   = [[...]]                   # required: m_y x m0

    [graph]
    h = 0.2                         # required: the paper's h > 0
    adjacency = [[...], ...]        # either: N x N, node 0 the leader,
                                    #   adjacency[i][j] > 0: i receives from j
    nodes = 7                       # or: the number of nodes N, with
    edges = [[0, 1, 1.0], ...]      #   [from, to, weight]: "to" receives from "from"
    undirected_followers = true     #   optional: add the reverse of every
                                    #   follower-follower edge (default true)

    [performance]
    C = [[...]]                     # either the p x n*m0 matrix,
    C_scale = 0.15                  # or C = C_scale * I

    [design]                        # optional
    gamma = 1.0                     # level of the Theorem 2 feasibility run
    eps = 0.25                      # its ε (omit: optimised)
    optimise = true                 # also run theorem2-optimal, spectrum, tune

    [simulation]                    # optional
    steps = 3000                    # undisturbed run
    theta0 = [1.0, 1.0, 1.0]        # leader's initial state (default: ones)
    disturbance_steps = 600         # run from rest under the paper's disturbance
    disturbance = "paper"           # "paper" or "none"
"""

import json
import numbers
import sys

import numpy as np

from ._validation import as_path, as_positive_int
from .exceptions import HinfTrackingError, InputTypeError, SpecError
from .problem import TrackingProblem

__all__ = ["load_spec", "problem_from_spec", "SpecOptions"]

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: TrackingProblem argument -> spec key, to name keys in error messages
_ARG_TO_KEY = {"leader_A": "leader.A", "m0": "leader.m0", "follower_A": "followers.A",
               "B_w": "followers.B_w", "E": "followers.E", "adjacency": "graph.adjacency",
               "C": "performance.C", "h": "graph.h", "dt": "dt"}


def load_spec(path):
    """Read a TOML (``.toml``) or JSON (``.json``) spec into a dict.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.toml`` or ``.json`` file.

    Returns
    -------
    dict

    Raises
    ------
    InputTypeError
        `path` is not a str or os.PathLike.
    SpecError
        Unreadable file, bad syntax, or an unknown extension.
    """
    path = as_path(path, "path")
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise SpecError(f"cannot read spec file {path!r}: {exc.strerror}") from None
    try:
        if path.endswith(".toml"):
            return tomllib.loads(raw.decode("utf-8"))
        if path.endswith(".json"):
            data = json.loads(raw.decode("utf-8"))
            if not isinstance(data, dict):
                raise SpecError(f"spec {path!r} must hold a JSON object at the top level")
            return data
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SpecError(f"spec {path!r} is not valid {path.rsplit('.', 1)[-1].upper()}: "
                        f"{exc}") from None
    raise SpecError(f"spec file must end in .toml or .json, got {path!r}")


def _get(spec, dotted, required=True, default=None):
    node = spec
    parts = dotted.split(".")
    for k, part in enumerate(parts):
        if not isinstance(node, dict):
            raise SpecError(f"spec key {'.'.join(parts[:k])!r} must be a table, "
                            f"got {type(node).__name__}")
        if part not in node:
            if required:
                raise SpecError(f"spec is missing the required key {dotted!r}"
                                " (see the schema in the README's 'Design specs')")
            return default
        node = node[part]
    return node


def _matrix(spec, key, required=True):
    value = _get(spec, key, required)
    if value is None:
        return None
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return np.array([[float(value)]])
    ok = isinstance(value, list) and value and all(
        isinstance(row, list) and row and all(isinstance(x, numbers.Real)
                                              and not isinstance(x, bool) for x in row)
        for row in value)
    if not ok:
        raise SpecError(f"spec key {key!r} must be a number or a non-empty list of rows "
                        f"of numbers (a matrix), got {value!r}")
    lengths = {len(row) for row in value}
    if len(lengths) != 1:
        raise SpecError(f"spec key {key!r} must have rows of equal length, got lengths "
                        f"{sorted(lengths)}")
    return np.array(value, dtype=float)


def _number(spec, key, required=True, default=None, integer=False):
    value = _get(spec, key, required, default)
    if value is None:
        return None
    kind = numbers.Integral if integer else numbers.Real
    if isinstance(value, bool) or not isinstance(value, kind):
        raise SpecError(f"spec key {key!r} must be {'an integer' if integer else 'a number'}"
                        f", got {value!r}")
    return int(value) if integer else float(value)


def _adjacency(spec):
    graph = _get(spec, "graph")
    if not isinstance(graph, dict):
        raise SpecError(f"spec key 'graph' must be a table, got {type(graph).__name__}")
    if "adjacency" in graph:
        return _matrix(spec, "graph.adjacency")
    if "edges" not in graph:
        raise SpecError("spec key 'graph' needs 'adjacency' (an N x N matrix) or "
                        "'nodes' and 'edges' ([from, to, weight] rows)")
    nodes = _number(spec, "graph.nodes", integer=True)
    if nodes < 2:
        raise SpecError(f"spec key 'graph.nodes' must be >= 2, got {nodes}")
    edges = graph["edges"]
    sym = _get(spec, "graph.undirected_followers", required=False, default=True)
    if not isinstance(sym, bool):
        raise SpecError(f"spec key 'graph.undirected_followers' must be true or false, "
                        f"got {sym!r}")
    A = np.zeros((nodes, nodes))
    if not isinstance(edges, list):
        raise SpecError(f"spec key 'graph.edges' must be a list, got {edges!r}")
    for k, edge in enumerate(edges):
        if not (isinstance(edge, list) and len(edge) in (2, 3)
                and all(isinstance(x, numbers.Real) and not isinstance(x, bool)
                        for x in edge)):
            raise SpecError(f"spec key 'graph.edges' entry {k} must be [from, to] or "
                            f"[from, to, weight], got {edge!r}")
        u, v = int(edge[0]), int(edge[1])
        w = float(edge[2]) if len(edge) == 3 else 1.0
        if not (0 <= u < nodes and 0 <= v < nodes) or u != edge[0] or v != edge[1]:
            raise SpecError(f"spec key 'graph.edges' entry {k} must name nodes 0..{nodes - 1}"
                            f", got {edge!r}")
        A[v, u] = w
        if sym and u != 0 and v != 0:
            A[u, v] = w
    return A


class SpecOptions:
    """Design and simulation options of a spec (with defaults).

    Parameters
    ----------
    spec : dict
        The spec, as from :func:`load_spec`.
    order : int
        The leader's order n*m0 (the length of ``simulation.theta0``).

    Raises
    ------
    SpecError
        A wrong type or value under ``[design]`` or ``[simulation]``; the
        message names the key.
    InputTypeError, ParameterError
        `spec` is not a dict, or `order` not a positive integer.
    """

    def __init__(self, spec, order):
        if not isinstance(spec, dict):
            raise InputTypeError(f"spec must be a dict, got {type(spec).__name__}")
        order = as_positive_int(order, "order")
        self.gamma = _number(spec, "design.gamma", required=False)
        self.eps = _number(spec, "design.eps", required=False)
        for key, value in (("design.gamma", self.gamma), ("design.eps", self.eps)):
            if value is not None and not (np.isfinite(value) and value > 0):
                raise SpecError(f"spec key {key!r} must be a positive number, got {value!r}")
        opt = _get(spec, "design.optimise", required=False, default=True)
        if not isinstance(opt, bool):
            raise SpecError(f"spec key 'design.optimise' must be true or false, got {opt!r}")
        self.optimise = opt
        self.steps = _number(spec, "simulation.steps", False, 3000, integer=True)
        self.disturbance_steps = _number(spec, "simulation.disturbance_steps", False, 600,
                                         integer=True)
        if self.steps < 1 or self.disturbance_steps < 1:
            raise SpecError("spec keys 'simulation.steps' and 'simulation.disturbance_steps'"
                            " must be positive integers")
        theta0 = _get(spec, "simulation.theta0", required=False)
        if theta0 is None:
            self.theta0 = np.ones(order)
        else:
            ok = isinstance(theta0, list) and all(isinstance(x, numbers.Real)
                                                  and not isinstance(x, bool) for x in theta0)
            if not ok or len(theta0) != order:
                raise SpecError(f"spec key 'simulation.theta0' must be a list of {order} "
                                f"numbers (the leader's order), got {theta0!r}")
            self.theta0 = np.array(theta0, dtype=float)
        dist = _get(spec, "simulation.disturbance", required=False, default="paper")
        if dist not in ("paper", "none"):
            raise SpecError(f"spec key 'simulation.disturbance' must be \"paper\" or "
                            f"\"none\", got {dist!r}")
        self.disturbance = dist


def problem_from_spec(spec):
    """Build the TrackingProblem and options of a spec dict.

    Raises
    ------
    SpecError
        A missing key, a wrong type or shape, or a graph that breaks the
        paper's assumptions; the message names the spec key.
    """
    if not isinstance(spec, dict):
        raise SpecError(f"spec must be a table/object, got {type(spec).__name__}")
    kwargs = dict(leader_A=_matrix(spec, "leader.A"),
                  m0=_number(spec, "leader.m0", integer=True),
                  follower_A=_matrix(spec, "followers.A"),
                  B_w=_matrix(spec, "followers.B_w"), E=_matrix(spec, "followers.E"),
                  adjacency=_adjacency(spec), h=_number(spec, "graph.h"))
    C = _matrix(spec, "performance.C", required=False)
    if C is None:
        scale = _number(spec, "performance.C_scale", required=False)
        if scale is None:
            raise SpecError("spec needs 'performance.C' (a matrix) or "
                            "'performance.C_scale' (C = C_scale * I)")
        C = scale * np.eye(kwargs["leader_A"].shape[0])
    kwargs["C"] = C
    dt = spec.get("dt", True)
    if dt is not True and (isinstance(dt, bool) or not isinstance(dt, numbers.Real)):
        raise SpecError(f"spec key 'dt' must be true or a positive number, got {dt!r}")
    kwargs["dt"] = dt
    try:
        problem = TrackingProblem(**kwargs)
    except HinfTrackingError as exc:
        msg = str(exc)
        for arg, key in _ARG_TO_KEY.items():
            if msg.startswith(arg + " "):
                msg = f"spec key {key!r}: " + msg
                break
        else:
            if "adjacency" in msg or "graph" in msg or "follower" in msg:
                msg = "spec key 'graph': " + msg
        raise SpecError(msg) from None
    return problem, SpecOptions(spec, problem.order)
