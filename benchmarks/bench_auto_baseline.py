"""Auto against the Nelder–Mead baseline on the rotation leaders (issue 22, item 3).

Per leader order (6, 12, 24, 48) and graph (the paper's, "paper"; the 20-follower ER
graph of README 11b, "er20"): ``synthesize(method="auto")`` and the baseline of
:func:`bench_tuning.nelder_mead_baseline` (multi-start Nelder–Mead on the exact network
norm from each ``scalable_starts`` gain in turn), each in its own child process with the
same budget (:data:`bench_tuning.DESIGN_BUDGET_S`), then γ_single
(``single_mode_lower_bound(problem).lower``) and the two-mode network bound
(``network_lower_bound(problem, time_limit=)``; it falls back to γ_single when F has
more than 6 entries, which every order here has: its ``method`` says which).

Usage::

    .venv/bin/python benchmarks/bench_auto_baseline.py --json auto.json   # ~15 min
    .venv/bin/python benchmarks/bench_auto_baseline.py --quick            # order 6, 5 s
    .venv/bin/python benchmarks/bench_auto_baseline.py --from-json auto.json
"""

import argparse
import json
import time

from _isolate import run_case
from bench_tuning import DESIGN_BUDGET_S, rotation_leader_problem
from common import machine

#: seconds for the two-mode network bound's search
NETWORK_BOUND_S = 30.0


def bounds_case(graph, order, time_limit=NETWORK_BOUND_S):
    """γ_single and the network bound (value, method, time) of one rotation leader."""
    import hinf_tracking as ht

    prob = rotation_leader_problem(graph, order)
    t0 = time.perf_counter()
    single = float(ht.single_mode_lower_bound(prob).lower)
    t1 = time.perf_counter()
    net = ht.network_lower_bound(prob, time_limit=time_limit)
    return {"graph": graph, "order": order, "gamma_single": single,
            "single_s": t1 - t0, "network": float(net.lower),
            "network_method": str(getattr(net, "method", "")),
            "network_s": time.perf_counter() - t1, "entries": prob.order * prob.m_y}


def sweep(quick=False, report=print):
    """Every (order, graph): auto, the baseline and the bounds, each in a child."""
    rows = []
    for order in [6] if quick else [6, 12, 24, 48]:
        budget = 5 if quick else DESIGN_BUDGET_S[order]
        for graph in ("paper", "er20"):
            row = {"order": order, "graph": graph, "budget_s": budget}
            for method in ("auto", "nelder_mead"):
                r = run_case("bench_tuning:design_case", 1.25 * budget + 10, graph=graph,
                             order=order, method=method, budget=budget)
                row[method] = r
            row["bounds"] = run_case("bench_auto_baseline:bounds_case", 120, graph=graph,
                                     order=order)
            rows.append(row)
            report(render_row(row))
    return rows


def _gamma(r):
    g = None if r.get("timeout") else r.get("achieved")
    return float("inf") if g is None else float(g)


def render_row(row):
    """One Markdown table row."""
    a, b = _gamma(row["auto"]), _gamma(row["nelder_mead"])
    bd = row["bounds"]
    single = bd.get("gamma_single", float("nan"))
    net = bd.get("network", float("nan"))
    met = "met" if a <= b else "**not met**"
    return (f"| {row['graph']} | {row['order']} | {row['budget_s']} s | {a:.4f} | {b:.4f} "
            f"| {a / b:.3f} | {met} | {single:.4f} | {net:.4f} ({bd.get('network_method', '?')},"
            f" {bd.get('network_s', float('nan')):.1f} s) | {a / net:.2f} |")


HEADER = ("| graph | order | budget (each) | auto γ | baseline γ | auto / baseline | "
          "auto ≤ baseline | γ_single | network bound (method, time) | auto / bound |\n"
          "| --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: |")


def render(rows, when, where):
    """The Markdown block of a run."""
    lines = [f"**Run of {when}** on `{where}`.", "", HEADER]
    lines += [render_row(r) for r in rows]
    lines += ["", "Auto statuses:", ""]
    lines += [f"- {r['graph']} {r['order']}: {str(r['auto'].get('status', ''))[:400]}"
              for r in rows]
    return "\n".join(lines)


def main():
    """Command line: run (or re-render) and print the block."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--from-json")
    args = ap.parse_args()
    if args.from_json:
        with open(args.from_json) as fh:
            saved = json.load(fh)
    else:
        print(HEADER, flush=True)
        saved = {"when": time.strftime("%Y-%m-%d"), "where": machine(),
                 "rows": sweep(args.quick, report=lambda s: print(s, flush=True))}
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(saved, fh, default=float)
    print(render(saved["rows"], saved["when"], saved["where"]))


if __name__ == "__main__":
    main()
