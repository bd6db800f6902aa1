"""Design specs: a user's problem as a TOML or JSON file.

Schema (keys in ``[brackets]`` are tables; see ``examples/ring6.toml``)::

    dt = true                       # optional: true or a sampling period > 0 (s)

    [leader]
    A  = [[...], ...]               # required: Â, order n*m0
    m0 = 1                          # required: follower order / block size, >= 1

    [followers]
    A   = [[...]]                   # required: follower A, m0 x m0
    B_w = [[...]]                   # required: m0 x m_w
    E   = [[...]]                   # required: m_y x m0

    [graph]
    h = 0.2                         # required: the paper's h > 0
    adjacency = [[...], ...]        # either: N x N weights >= 0, node 0 the leader,
                                    #   adjacency[i][j] > 0: i receives from j
    nodes = 7                       # or: the number of nodes N >= 2, with
    edges = [[0, 1, 1.0], ...]      #   [from, to, weight > 0]: "to" receives from "from"
    undirected_followers = true     #   optional: add the reverse of every
                                    #   follower-follower edge (default true)
    directed = false                # optional: directed follower links (the
                                    #   directed routes run instead of Theorem 2)

    [performance]
    C = [[...]]                     # either the p x n*m0 matrix,
    C_scale = 0.15                  # or C = C_scale * I (C_scale > 0)

    [design]                        # optional
    gamma = 1.0                     # level of the Theorem 2 feasibility run (> 0)
    eps = 0.25                      # its ε > 0 (omit: optimised)
    optimise = true                 # also run theorem2-optimal, spectrum, tune
    optimality_time = 60            # optional: bracket the optimum for 60 s

    [simulation]                    # optional
    steps = 3000                    # undisturbed run (steps >= 1)
    theta0 = [1.0, 1.0, 1.0]        # leader's initial state, n*m0 entries (default: ones)
    disturbance_steps = 600         # run from rest under the paper's disturbance (steps)
    disturbance = "paper"           # "paper" or "none"

    [constraints]                   # optional (see examples/robust.toml)
    radius = 0.98                   # every mode's spectral radius < r, 0 < r <= 1
    lambda_range = [-0.5, 0.95]     # certify for every D̆ spectrum in [a, b], -1 < a <= b < 1
                                    #   (must cover this graph's own spectrum)

    [robustness]                    # optional: link_failures on the design's F
    link_failures = 1               # k links failing together (required here)
    budget = 200                    # k >= 2: sample at most this many combinations
    seed = 0                        # seed of that sample (>= 0)
    include_pinning = true          # pinning links may fail too (default true)

    [study]                         # optional: run_study(random_failure_case, ...)
    cases = [{n_followers = 6, seed = 1}, ...]    # either explicit cases,
    n_followers = [4, 8]            # or a grid (not both): each case key a value or a list
    graph = "ring"                  #   "path", "ring", "complete" or "random" (graphs)
    pin_fraction = 0.2              #   in (0, 1] (pin_fractions)
    h = 0.2                         #   > 0 (hs)
    seeds = [0, 1]                  #   >= 0 (or seed; not both)
    failures = 1                    #   links that fail, >= 0
    edge_prob = 0.3                 #   in [0, 1], the "random" family
    weight = 1.0                    #   follower edge weight > 0
    pin = 1.0                       #   pinning gain > 0
    scheduler = "serial"            # "serial", "threads", "processes" (or an address:
                                    #   only with --allow-remote-scheduler, see below)
    n_workers = 2                   # local cluster size ("threads"/"processes"), 1..256
    out = "study.parquet"           # parquet store (and study.csv) in --out DIR
    gain = "paper"                  # "paper": the printed F; "design": ours (3 x 1)

Every key has a type, a range and a unit: :data:`hinf_tracking.app.schema.SCHEMA`
holds them (``hinf-tracking schema`` prints the table).  A spec is checked
against it before anything is built: an unknown or misspelt key at any level
fails with ``did you mean '...'``; ``adjacency`` excludes ``nodes``,
``edges`` and ``undirected_followers``, ``C`` excludes ``C_scale``, and
``study.cases`` the grid keys; NaN and inf are refused everywhere; every
error names its full dotted key (``graph.edges[3][0]``).

Sizes are checked before anything of that size is allocated
(:mod:`hinf_tracking.app.budget`): the dense route of ``graph.nodes``, the
simulations' steps x followers, the study cases a grid expands to and each
case's graph, the link failures evaluated, and the nesting of the file.
Each refusal is a :class:`~hinf_tracking.exceptions.BudgetError` giving the
estimate, the limit and the flag that raises it (``--max-memory``,
``--max-cases``, ``--max-depth``).

**Scheduler addresses are opt-in.**  ``study.scheduler = "tcp://host:8786"``
connects a ``distributed.Client`` to that host, and a Client deserialises
what the scheduler sends back with pickle: a spec written by someone else
could make this run execute code of their choosing.  A spec's address is
therefore refused unless ``allow_remote_scheduler=True``
(``hinf-tracking design --allow-remote-scheduler``); "serial", "threads" and
"processes" (clusters started here) are always allowed.  To use a cluster
you trust: start ``dask scheduler`` and ``dask worker`` yourself, on hosts you
control, reachable only from your own network (or over ``tls://`` with the
certificates of ``distributed.comm.tls`` in the dask config), and pass the
flag only with a spec whose address you have read.
"""

import json
import sys

import numpy as np

from ._spec_fields import matrix_at
from ._spec_study import study_options
from .budget import (DEFAULT_MAX_DEPTH, as_limits, check_count, check_memory,
                     dense_route_bytes, lmi_bytes, nesting_depth, simulation_bytes)
from .schema import OPTION_SECTIONS, check_spec, spec_value
from .._validation import as_lambda_pair, as_path, as_positive_int
from ..exceptions import HinfTrackingError, InputTypeError, SpecError
from ..core.problem import TrackingProblem, as_lambda_range

__all__ = ["load_spec", "problem_from_spec", "SpecOptions"]

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: TrackingProblem argument -> spec key, to name keys in error messages
_ARG_TO_KEY = {"leader_A": "leader.A", "m0": "leader.m0", "follower_A": "followers.A",
               "B_w": "followers.B_w", "E": "followers.E", "adjacency": "graph.adjacency",
               "C": "performance.C", "h": "graph.h", "dt": "dt"}


class _JsonObject(dict):
    """A JSON object that remembers the keys it was given twice (``duplicates``)."""

    duplicates = ()


def _json_object(pairs):
    obj = _JsonObject(pairs)
    if len(obj) != len(pairs):
        seen = set()
        obj.duplicates = [k for k, _ in pairs if k in seen or seen.add(k)]
    return obj


def load_spec(path, max_depth=None):
    """Read a TOML (``.toml``) or JSON (``.json``) spec into a dict.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.toml`` or ``.json`` file.
    max_depth : int, optional
        The most brackets the file may nest (default
        :data:`~hinf_tracking.app.budget.DEFAULT_MAX_DEPTH`), checked on the
        text before it is parsed.

    Returns
    -------
    dict
        A JSON object given a key twice keeps the keys it repeated in a
        ``duplicates`` attribute (refused by
        :func:`~hinf_tracking.app.schema.check_spec`).

    Raises
    ------
    InputTypeError
        `path` is not a str or os.PathLike.
    SpecError
        Unreadable file, bad syntax, nesting deeper than `max_depth`, or an
        unknown extension.
    """
    path = as_path(path, "path")
    max_depth = DEFAULT_MAX_DEPTH if max_depth is None else as_positive_int(max_depth,
                                                                            "max_depth")
    kind = path.rsplit(".", 1)[-1].upper() if path.endswith((".toml", ".json")) else None
    if kind is None:
        raise SpecError(f"spec file must end in .toml or .json, got {path!r}")
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise SpecError(f"cannot read spec file {path!r}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8-sig")      # a byte-order mark (as some editors write) is fine
    except UnicodeDecodeError as exc:
        raise SpecError(f"spec {path!r} is not valid {kind}: {exc}") from None
    depth = nesting_depth(text, toml=kind == "TOML")
    if depth > max_depth:
        raise SpecError(f"spec {path!r} nests brackets {depth} deep, above the limit of "
                        f"{max_depth} (a spec needs at most 4): raise it with "
                        f"--max-depth {depth} if this file is meant")
    try:
        data = tomllib.loads(text) if kind == "TOML" else json.loads(
            text, object_pairs_hook=_json_object)
    except RecursionError:
        raise SpecError(f"spec {path!r} nests brackets too deep to parse "
                        f"(the limit is {max_depth})") from None
    except (tomllib.TOMLDecodeError, ValueError) as exc:   # or a 5000-digit number
        raise SpecError(f"spec {path!r} is not valid {kind}: "
                        f"{str(exc).splitlines()[0].split('; use sys.')[0]}") from None
    if not isinstance(data, dict):
        raise SpecError(f"spec {path!r} must hold a JSON object at the top level")
    return data


def _nodes(spec):
    """N, from ``graph.nodes`` or the rows of ``graph.adjacency``, and its key."""
    graph = spec["graph"]
    if "adjacency" in graph:
        rows = graph["adjacency"]
        return (len(rows) if isinstance(rows, list) else 1), "graph.adjacency"
    return graph["nodes"], "graph.nodes"


def _adjacency(spec):
    """The dense adjacency of a checked spec (its size within the budget)."""
    graph = spec["graph"]
    if "adjacency" in graph:
        return matrix_at(spec, "graph.adjacency")
    nodes = graph["nodes"]
    sym = graph.get("undirected_followers", not graph.get("directed", False))
    A = np.zeros((nodes, nodes))
    for edge in graph["edges"]:
        u, v = int(edge[0]), int(edge[1])
        w = float(edge[2]) if len(edge) == 3 else 1.0
        A[v, u] = w
        if sym and u != 0 and v != 0:
            A[u, v] = w
    return A


def _link_failures_count(problem, k, budget, pins):
    """How many link failures ``[robustness]`` evaluates, and the number of links."""
    from ..robust.robustness import DEFAULT_BUDGET, graph_links

    n_links = len(graph_links(problem.adjacency, include_pinning=pins))
    if k > n_links:
        return None, n_links
    if k == 1:
        return n_links, n_links
    cap, total = DEFAULT_BUDGET if budget is None else budget, 1
    for i in range(min(k, n_links - k)):       # C(n, i + 1) grows while i + 1 <= n / 2
        total = total * (n_links - i) // (i + 1)
        if total >= cap:
            return cap, n_links
    return total, n_links


def _constraints(spec, problem):
    """``[constraints]``: ``radius`` (checked by the schema) and ``lambda_range``,
    checked by its owner (``as_lambda_range``: it must cover the graph's spectrum)."""
    radius = spec_value(spec, "constraints.radius") if "constraints" in spec else None
    rng = spec.get("constraints", {}).get("lambda_range")
    if rng is not None:
        try:
            rng = as_lambda_range(problem, tuple(rng)) if problem is not None else \
                as_lambda_pair(tuple(rng))
        except (ValueError, TypeError) as err:
            raise SpecError(f"spec key 'constraints.lambda_range': {err}") from None
    return (None if radius is None else float(radius)), rng


def _robustness(spec, problem, limits):
    """``[robustness]``: k against the number of links, and the evaluations counted."""
    table = spec.get("robustness")
    if table is None:
        return None
    k = table["link_failures"]
    budget, seed = table.get("budget"), table.get("seed")
    pins = table.get("include_pinning", True)
    if problem is not None:
        count, n_links = _link_failures_count(problem, k, budget, pins)
        if count is None:
            raise SpecError(f"spec key 'robustness.link_failures' must be an integer from 1 "
                            f"to the number of links ({n_links}), got {k}")
        check_count(count, limits, f"[robustness] link_failures = {k} on {n_links} links",
                    "lower robustness.budget (k >= 2) or robustness.link_failures")
    return {"k": k, "budget": budget, "seed": seed, "include_pinning": pins}


class SpecOptions:
    """Design and simulation options of a spec (with defaults).

    Parameters
    ----------
    spec : dict
        The spec, as from :func:`load_spec`.
    order : int
        The leader's order n*m0 (the length of ``simulation.theta0``).
    problem : TrackingProblem, optional
        The spec's problem: with it, ``constraints.lambda_range`` is checked
        to cover its spectrum, ``robustness.link_failures`` against its
        number of links, and the simulations against the memory budget.
    limits : hinf_tracking.app.budget.Limits, optional
        The size limits (default: the defaults of
        :class:`~hinf_tracking.app.budget.Limits`).
    allow_remote_scheduler : bool, optional
        Accept a scheduler address in ``study.scheduler`` (see the module
        docstring: a dask Client unpickles what the scheduler sends).

    Attributes
    ----------
    gamma, eps : float or None
        ``[design]`` (None: minimised, optimised).
    optimise : bool
    optimality_time : float or None
        ``design.optimality_time``: seconds for the optimum bracket.
    steps, disturbance_steps : int
    theta0 : ndarray
    disturbance : {"paper", "none"}
    radius, lambda_range : float, (float, float) or None
        ``[constraints]``, passed to ``synthesize`` (None: not given).
    robustness : dict or None
        ``[robustness]``: ``k``, ``budget``, ``seed``, ``include_pinning``.
    study : dict or None
        ``[study]``: ``cases`` (list of dicts for ``random_failure_case``),
        ``scheduler``, ``n_workers``, ``out`` and ``csv`` (paths relative to
        the output directory), ``gain`` ("paper" or "design").

    Raises
    ------
    SpecError
        A wrong key, type or value under ``[design]``, ``[simulation]``,
        ``[constraints]``, ``[robustness]`` or ``[study]`` (the message names
        the key), or a scheduler address without `allow_remote_scheduler`.
    BudgetError
        The simulations, the study or the link failures exceed `limits`.
    InputTypeError, ParameterError
        `spec` is not a dict, or `order` not a positive integer.
    """

    def __init__(self, spec, order, problem=None, *, limits=None,
                 allow_remote_scheduler=False):
        if not isinstance(spec, dict):
            raise InputTypeError(f"spec must be a dict, got {type(spec).__name__}")
        order = as_positive_int(order, "order")
        limits = as_limits(limits)
        check_spec(spec, OPTION_SECTIONS)
        gamma, eps = spec_value(spec, "design.gamma"), spec_value(spec, "design.eps")
        self.gamma = None if gamma is None else float(gamma)
        self.eps = None if eps is None else float(eps)
        self.optimise = spec_value(spec, "design.optimise")
        opt_time = spec_value(spec, "design.optimality_time")
        self.optimality_time = None if opt_time is None else float(opt_time)
        self.steps = spec_value(spec, "simulation.steps")
        self.disturbance_steps = spec_value(spec, "simulation.disturbance_steps")
        theta0 = spec_value(spec, "simulation.theta0")
        if theta0 is not None and len(theta0) != order:
            raise SpecError(f"spec key 'simulation.theta0' must be a list of {order} "
                            f"numbers (the leader's order), got {len(theta0)}")
        self.theta0 = np.ones(order) if theta0 is None else np.array(theta0, dtype=float)
        self.disturbance = spec_value(spec, "simulation.disturbance")
        if problem is not None:
            check_memory(simulation_bytes(problem.n_followers, order, problem.p, problem.m_w,
                                          self.steps, self.disturbance_steps), limits,
                         f"the trajectories of simulation.steps = {self.steps} and "
                         f"simulation.disturbance_steps = {self.disturbance_steps} "
                         f"({problem.n_followers} followers)",
                         "lower simulation.steps or simulation.disturbance_steps")
        self.radius, self.lambda_range = _constraints(spec, problem)
        self.robustness = _robustness(spec, problem, limits)
        self.study = study_options(spec, problem, limits, allow_remote_scheduler)


def problem_from_spec(spec, limits=None, *, allow_remote_scheduler=False):
    """Build the TrackingProblem and options of a spec dict.

    Parameters
    ----------
    spec : dict
        As from :func:`load_spec`.
    limits : hinf_tracking.app.budget.Limits, optional
        The size limits (default: the defaults).
    allow_remote_scheduler : bool, optional
        Accept a scheduler address in ``study.scheduler``.

    Returns
    -------
    problem : TrackingProblem
    options : SpecOptions

    Raises
    ------
    SpecError
        An unknown, missing or excluded key, a wrong type, range or shape, or
        a graph that breaks the paper's assumptions; the message names the
        spec key.
    BudgetError
        The dense route of the graph, the simulations, the study or the link
        failures would exceed `limits`; refused before they are allocated.
    """
    check_spec(spec)
    limits = as_limits(limits)
    n_nodes, key = _nodes(spec)
    check_memory(dense_route_bytes(n_nodes), limits,
                 f"spec key {key!r} = {n_nodes} nodes: the dense route (the adjacency, D̆ "
                 "and its eigenvalues)", "use fewer nodes")
    kwargs = dict(leader_A=matrix_at(spec, "leader.A"), m0=spec["leader"]["m0"],
                  follower_A=matrix_at(spec, "followers.A"),
                  B_w=matrix_at(spec, "followers.B_w"), E=matrix_at(spec, "followers.E"),
                  adjacency=_adjacency(spec), h=float(spec["graph"]["h"]),
                  require_undirected=not spec["graph"].get("directed", False))
    order = kwargs["leader_A"].shape[0]
    check_memory(lmi_bytes(order), limits,
                 f"spec key 'leader.A' of order {order}: setting up Theorem 2's LMI",
                 "use a leader of lower order")
    C = matrix_at(spec, "performance.C")
    if C is None:
        C = float(spec["performance"]["C_scale"]) * np.eye(kwargs["leader_A"].shape[0])
    kwargs["C"] = C
    dt = spec_value(spec, "dt")
    kwargs["dt"] = dt if dt is True else float(dt)
    try:
        problem = TrackingProblem(**kwargs)
    except HinfTrackingError as exc:
        msg = str(exc)
        for arg, name in _ARG_TO_KEY.items():
            if msg.startswith(arg + " "):
                msg = f"spec key {name!r}: " + msg
                break
        else:
            if "adjacency" in msg or "graph" in msg or "follower" in msg:
                msg = "spec key 'graph': " + msg
        raise SpecError(msg) from None
    return problem, SpecOptions(spec, problem.order, problem, limits=limits,
                                allow_remote_scheduler=allow_remote_scheduler)
