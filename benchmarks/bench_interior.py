"""Issue 19: the network norm when g peaks inside the spectrum, and the route chosen by cost.

    .venv/bin/python benchmarks/bench_interior.py            # full sizes (see README)
    .venv/bin/python benchmarks/bench_interior.py --quick    # small sizes, a smoke test
    .venv/bin/python benchmarks/bench_interior.py --json out.json
    .venv/bin/python benchmarks/bench_interior.py --from-json out.json --write  # README block

Cases (each in a fresh interpreter under a wall-clock guard, ``_isolate.run_case``):

- a randomly numbered 2-D mesh pinned along two sides, whose spectrum is known in
  closed form (``tests/test_spectral_routes.mesh``), exact against the closed form;
- Erdős–Rényi graphs (mean degree 6, 1 % pinned), exact against the dense route
  (every eigenvalue from LAPACK, every distinct mode: ``ModeFamily.worst_mode``);
- each with an interior-peak gain (``A_HUMP``/``F_HUMP`` of the tests, F scaled by
  1/(1 − λmin): one hump of g inside [λmin, λmax]) and with the paper's leader and
  printed F (g peaks at λmax: the end-peak case, no regression).

What is timed is ``network_norm(ModeFamily(prob, F))`` (``spectrum="auto"``: the
route by predicted cost, the prediction included) and, for the ratio, the route
that ``spectrum_route`` (by size alone, the rule before issue 19) gives, on a
fresh problem (nothing cached), stopped after OLD_BUDGET_S seconds; when both
take the same single route the second run is skipped.  The graph and the problem
are built outside the timers.  The reference (closed form, or dense: every
eigenvalue and every distinct mode) is computed after both, in the same child, on
the auto run's problem (its eigenvalues are reused when the auto run computed them).
"""

import argparse
import json
import os
import sys
import time

import numpy as np

from _isolate import run_case
from common import F_PAPER, HERE, ROOT, ht, machine, problem_on

sys.path.insert(0, os.path.join(ROOT, "tests"))

#: (graph, followers or mesh side, gain, guard seconds) of the full run: the
#: issue's table (mesh 10⁵, Erdős–Rényi 10⁴ and 10⁵, random geometric 10⁵),
#: interior and end peaks, and the mesh and ER of 10⁴ of the run before
FULL = [("mesh", 100, "interior", 900), ("mesh", 316, "interior", 900),
        ("er", 10_000, "interior", 900), ("er", 100_000, "interior", 400),
        ("rgg", 100_000, "interior", 600),
        ("mesh", 100, "end", 600), ("mesh", 316, "end", 600), ("er", 10_000, "end", 600),
        ("er", 100_000, "end", 600), ("rgg", 100_000, "end", 600)]
QUICK = [("mesh", 60, "interior", 120), ("er", 3050, "interior", 120),
         ("rgg", 3050, "interior", 120),
         ("mesh", 60, "end", 120), ("er", 3050, "end", 120)]
#: no dense reference above this many followers (every eigenvalue does not fit)
REFERENCE_MAX = 20_000
#: the rule before issue 19 is not run past this many seconds (a bracket then)
OLD_BUDGET_S = 300.0


def _graph(graph, size, seed=1):
    """``(adjacency, closed-form eigenvalues or None)``."""
    from test_spectral_routes import mesh

    from hinf_tracking.core.graphs import erdos_renyi_adjacency, random_geometric_adjacency

    if graph == "mesh":
        return mesh(size, size, seed)
    if graph == "rgg":
        return random_geometric_adjacency(size, 6.0, 0.01, seed=seed), None
    return erdos_renyi_adjacency(size, 6.0, 0.01, seed=seed), None


def _problem(adj, ev, gain):
    from test_spectral_routes import hump_problem

    if gain == "end":
        return problem_on(adj), F_PAPER
    return hump_problem(adj, lam_min=None if ev is None else ev[0])


def _fields(rep):
    return {"kind": rep.kind, "lower": rep.lower, "upper": rep.upper, "lam": rep.lam,
            "route": rep.route, "norms": rep.norm_evaluations, "seconds": rep.seconds,
            "predicted": {r.route: r.predicted for r in rep.routes},
            "actual": {r.route: r.actual for r in rep.routes},
            "prediction_s": rep.prediction_seconds}


def case(graph, size, gain, old=True):
    """One graph and gain: the route by cost, the rule by size, the reference."""
    from hinf_tracking.spectral.spectral_norm import network_norm, spectrum_route

    adj, ev = _graph(graph, size)
    prob, F = _problem(adj, ev, gain)
    out = {"graph": graph, "followers": prob.n_followers, "gain": gain}
    t0 = time.perf_counter()
    rep = network_norm(ht.ModeFamily(prob, F), progress=False)
    out["auto_s"] = time.perf_counter() - t0
    out["auto"] = _fields(rep)
    spec = spectrum_route(prob)
    out["old_route"] = "dense" if spec is None else spec.route
    if old and out["old_route"] == rep.route and len(rep.routes) == 1:
        out["old_s"], out["old"] = out["auto_s"], out["auto"]      # the same computation
        out["old_same"] = True
    elif old:
        fresh = _problem(adj, ev, gain)[0]    # a fresh problem: nothing cached by the auto run
        spec = spectrum_route(fresh)
        fam = ht.ModeFamily(fresh, F)
        t0 = time.perf_counter()
        # the same interval budget is a time budget here: stop it at OLD_BUDGET_S
        old_rep = _old_route(fam, spec, t0 + OLD_BUDGET_S)
        out["old_s"] = time.perf_counter() - t0
        out["old"] = _fields(old_rep) if old_rep is not None else None
    t0 = time.perf_counter()
    fam = ht.ModeFamily(prob, F)
    if ev is not None:
        from hinf_tracking.analysis.family import unique_eigenvalues

        unique, _ = unique_eigenvalues(ev)
        norms = fam.curve(unique)[0]
        k = int(np.argmax(norms))
        ref, lam, how = float(norms[k]), float(unique[k]), "closed form"
        lo, hi = float(ev[0]), float(ev[-1])
    elif prob.n_followers <= REFERENCE_MAX:
        lam, ref, _ = fam.worst_mode()
        lo, hi = float(prob.eigenvalues[0]), float(prob.eigenvalues[-1])
        how = "dense"
    else:                                   # no reference: the enclosure says where λ lies
        lam, ref, how = rep.lam, float("nan"), "none (too large for dense)"
        ends = prob.spectrum.extremes()
        lo, hi = float(ends[0].value), float(ends[1].value)
    out.update({"ref": ref, "ref_lam": float(lam), "ref_how": how,
                "ref_s": time.perf_counter() - t0,
                "interior": bool(lo < lam < hi), "lambda_range": [lo, hi]})
    out["rel_error"] = abs(rep.lower - ref) / ref if rep.exact and np.isfinite(ref) else None
    return out


def _old_route(fam, spec, deadline):
    """network_norm over `spec` (the rule before issue 19), stopped at `deadline`."""
    from hinf_tracking.spectral import spectral_norm

    search, _ = spectral_norm._run_route(fam, spec, 1e-6, 20000, False, deadline)
    exact, lower, upper = search.bounds()

    class Rep:                                          # the fields _fields reads
        kind = "exact" if exact and not search.timed_out else "bracket"
        route = search.src.route
        norm_evaluations = fam.evaluations
        seconds = float("nan")
        routes = ()
        prediction_seconds = 0.0
    Rep.lower, Rep.upper, Rep.lam = lower, upper, search.best_lam
    return Rep


def run(cases, report=print):
    rows = []
    for graph, size, gain, guard in cases:
        r = run_case("bench_interior:case", guard, graph=graph, size=size, gain=gain)
        rows.append(r)
        report(json.dumps(r, default=float)[:400])
    return rows


def _fmt_s(x, inf="inf"):
    if x is None or np.isnan(x):
        return "—"
    return inf if np.isinf(x) else f"{x:.2f} s"


def _kind(a):
    """"exact", or the bracket and its relative width."""
    if a["kind"] == "exact":
        return "exact"
    width = (a["upper"] - a["lower"]) / a["lower"] if a["lower"] > 0 else float("inf")
    return f"bracket [{a['lower']:.10g}, {a['upper']:.10g}], {width:.1e} wide"


def render(rows, when, where):
    """The README block of a run."""
    head = (f"**Run of {when}** on `{where}` (`benchmarks/bench_interior.py`).\n\n"
            "| graph | followers | gain | argmax λ interior | route (auto) | auto | "
            "predicted per route | rule by size (before) | before | before / auto | "
            "reference | relative error |\n"
            "| --- | ---: | --- | --- | --- | ---: | --- | --- | ---: | ---: | --- | ---: |")
    lines = [head]
    for r in rows:
        if r.get("timeout") or "error" in r:
            lines.append(f"| {r.get('graph')} | {r.get('size')} | {r.get('gain')} | — | — | "
                         f"timeout after {r.get('timeout_s', '?')} s"
                         f"{' (' + r['error'] + ')' if 'error' in r else ''}"
                         " | — | — | — | — "
                         "| — | — |")
            continue
        a, o = r["auto"], r.get("old")
        ref = r["ref"] if r["ref"] is not None else float("nan")
        pred = a["predicted"]
        pred_s = (" / ".join(
            f"{k} {_fmt_s(v, 'does not fit' if k == 'dense' else 'inf (no exact answer)')}"
            for k, v in pred.items()) if len(pred) > 1 else "— (one route)")
        before = "—" if o is None else (
            f"{o['kind']}" + ("" if o["kind"] == "exact"
                              else f" [{o['lower']:.10g}, {o['upper']:.10g}]"))
        ratio = (r["old_s"] / r["auto_s"]) if o is not None else float("nan")
        err = "—" if r["rel_error"] is None else f"{r['rel_error']:.1e}"
        lines.append(
            f"| {r['graph']} | {r['followers']:,} | {r['gain']} | "
            f"{'yes' if r['interior'] else 'no'} ({r['ref_lam']:.4f}) | {a['route']} "
            f"({_kind(a)}) | {r['auto_s']:.2f} s | {pred_s} | {r.get('old_route', '—')}: "
            f"{before} | {_fmt_s(r.get('old_s'))} | {ratio:.2f}x | {r['ref_how']}"
            f"{f' {ref:.10g}' if np.isfinite(ref) else ''} | {err} |")
    return "\n".join(lines)


def main(argv=None):
    import datetime

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--from-json")
    ap.add_argument("--write", action="store_true",
                    help="rewrite the issue19 block of benchmarks/README.md")
    args = ap.parse_args(argv)
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as fh:
            saved = json.load(fh)
        rows, when, where = saved["rows"], saved["date"], saved["machine"]
    else:
        where, when = machine(), datetime.date.today().isoformat()
        print(where, flush=True)
        rows = run(QUICK if args.quick else FULL)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"date": when, "machine": where, "rows": rows}, fh, default=float)
    text = render(rows, when, where)
    print(text)
    if args.write:
        write_readme(text)
    return rows


def write_readme(text, path=os.path.join(HERE, "README.md")):
    """Replace the block between the issue19 markers of `path` by `text`."""
    import render as markdown

    start, end = markdown.markers("issue19")
    with open(path, encoding="utf-8") as fh:
        old = fh.read()
    head, rest = old.split(start, 1)
    _, tail = rest.split(end, 1)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(head + start + "\n" + text + "\n" + end + tail)


if __name__ == "__main__":
    sys.path.insert(0, HERE)
    main()
