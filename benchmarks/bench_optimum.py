"""§12 (issue 22): the paper example's certified global optimum, against Theorem 2,
the spectrum LMI, γ_single and the two-mode network bound.

    .venv/bin/python benchmarks/bench_optimum.py            # full (target: <= 10 min)
    .venv/bin/python benchmarks/bench_optimum.py --quick    # 60 s budgets

Every number is computed here; nothing is copied from the paper.
"""

import argparse
import datetime

from common import ht, machine, timed

from hinf_tracking.synthesis import global_optimum, network_lower_bound, single_mode_lower_bound


def optimum_case(time_limit=600.0, bound_time=60.0):
    """The paper example: LMI designs, the optimum bracket and the lower bounds."""
    prob = ht.paper_example()
    out = {}
    for method in ("theorem2", "spectrum"):
        t, d = timed(lambda m=method: ht.synthesize(prob, method=m))
        out[method] = {"gamma": float(d.gamma), "achieved": float(d.achieved_gamma),
                       "time": t}
    t, single = timed(lambda: single_mode_lower_bound(prob))
    out["single"] = {"lower": single.lower, "upper": single.upper, "time": t}
    t, opt = timed(lambda: global_optimum(prob, time_limit=time_limit))
    out["optimum"] = {"lower": opt.lower, "upper": opt.upper, "gap": opt.gap,
                      "kind": opt.kind, "boxes": opt.boxes_explored, "time": t,
                      "F": opt.F.ravel().tolist(), "box_kind": opt.details["box_kind"],
                      "summary": opt.summary()}
    t, nb = timed(lambda: network_lower_bound(prob, time_limit=bound_time))
    out["network"] = {"lower": nb.lower, "upper": nb.upper, "boxes": nb.boxes_explored,
                      "time": t, "method": nb.method}
    return out


def render(res):
    opt, single, net = res["optimum"], res["single"], res["network"]
    lines = [f"**Run of {datetime.date.today()}** on `{machine()}`.", "",
             "| quantity | value | / optimum's lower end | time |",
             "| --- | ---: | ---: | ---: |"]
    lo = opt["lower"]
    rows = [("global optimum, lower end (proven)", lo, opt["time"]),
            ("global optimum, upper end (a gain's exact norm)", opt["upper"], None),
            ("Theorem 2, certified γ", res["theorem2"]["gamma"], res["theorem2"]["time"]),
            ("Theorem 2, achieved γ", res["theorem2"]["achieved"], None),
            ("spectrum LMI, certified γ", res["spectrum"]["gamma"], res["spectrum"]["time"]),
            ("spectrum LMI, achieved γ", res["spectrum"]["achieved"], None),
            ("two-mode network bound (proven)", net["lower"], net["time"]),
            ("γ_single, proven lower end", single["lower"], single["time"])]
    for name, val, t in rows:
        lines.append(f"| {name} | {val:.5f} | {val / lo:.3f} | "
                     + (f"{t:.1f} s |" if t is not None else "— |"))
    lines += ["", f"Bracket: [{lo:.5f}, {opt['upper']:.5f}], gap "
              f"{100 * opt['gap']:.2f} % ({opt['kind']}, {opt['boxes']} boxes, box: "
              f"{opt['box_kind']}); gain {opt['F']}.", "", opt["summary"]]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    res = optimum_case(60.0, 30.0) if args.quick else optimum_case()
    print(render(res))


if __name__ == "__main__":
    main()
