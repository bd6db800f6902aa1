"""The CLI's stages and tables for a directed follower graph (``graph.directed = true``).

Theorem 2 and the spectrum LMI need an undirected graph, so the pipeline runs the
directed routes instead: the disk design, its string-stable variant, the tuned
gain (when the stacked system is small enough for AB13DD), and the network norm
of every gain on the stacked system (:mod:`hinf_tracking.directed`), each with
the route that measured it.  Private module: :mod:`hinf_tracking.app.cli` is its
only user.
"""

from ..exceptions import HinfTrackingError
from ._cli_stages import analyse, simulate_runs

__all__ = []  # private module


def _designs(problem, progress):
    from ..directed.design import disk_synthesize
    from ..tuning.optimiser import tune

    out, failed = [], []
    for label, make in (("disk", lambda: disk_synthesize(problem)),
                        ("disk (string stable)",
                         lambda: disk_synthesize(problem, string_stable=True))):
        progress(f"directed design: {label}")
        try:
            out.append(make())
        except HinfTrackingError as exc:
            failed.append((label, str(exc)))
    if out:
        progress("directed design: tune on the stacked network norm")
        try:
            out.append(tune(problem, min(out, key=lambda d: d.gamma).F, maxiter=100,
                            time_limit=60.0))
        except HinfTrackingError as exc:
            failed.append(("tune", str(exc)))
    return out, failed


def directed_run(opts, progress):
    """The stages of a directed graph; the same keys as the undirected run where
    they mean the same (``analysis``, ``norms``, ``simulation``, ``F``, ``written``)
    and ``directed`` for the designs."""
    from ..directed.norm import directed_network_norm
    from ..exceptions import InfeasibleError

    problem = opts.problem
    run = {"written": []}
    progress("analysis: κ, D̆ and its (complex) eigenvalues")
    run["analysis"] = analyse(problem)
    designs, failed = _designs(problem, progress)
    if not designs:
        raise InfeasibleError("no directed design succeeded: " + "; ".join(
            f"{label}: {reason}" for label, reason in failed))
    best = min(designs, key=lambda d: d.gamma)
    run["F"] = best.F
    gains = [(d.method, d.F) for d in designs]
    if opts.reference_F is not None:
        gains.insert(0, ("paper's printed F", opts.reference_F))
    progress("network H∞ norms on the stacked system")
    rows = []
    for label, F in gains:
        res = directed_network_norm(problem, F)
        rows.append({"gain": label, "kind": res.kind, "lower": res.lower, "upper": res.upper,
                     "route": res.route, "seconds": res.seconds})
    run["directed"] = {"designs": [d.summary() for d in designs], "failed": failed,
                       "norms": rows}
    run["norms"] = []
    progress("agent-level simulations")
    run["simulation"] = simulate_runs(problem, best, opts.steps, opts.disturbance_steps,
                                      opts.theta0, opts.disturbance)
    run["simulation"]["entry"]["gain"] = f"the {best.method} gain, the smallest certified gamma"
    return run
