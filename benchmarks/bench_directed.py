"""Directed follower graphs (issue 23): the network norm and the certified design.

Graphs: the predecessor-following platoon (``platoon_adjacency``), the directed
ring with ``max(1, N // 10)`` pins (``directed_ring_adjacency``) and the random
digraph (``random_directed_adjacency(N, in_degree=3, seed=0)``: each follower
hears about 3 others plus a chain), for N = 10, 100, 300, 1,000 and 10⁴ followers,
with the paper's leader and printed F.  Each measurement runs in its own
interpreter (``_isolate.run_case``) under a wall-clock guard:

* ``directed_network_norm(prob, F, route="sparse")`` (``route="platoon"``, the
  Toeplitz route, for the platoon; ``route="periodic"``, the Bloch route, for
  the ring when it has a period), timed (kind, ends, relative width,
  evaluations);
* the reference ``route="direct"`` (AB13DD on the stacked system) up to
  `DIRECT_MAX` followers, and the ratio direct / route of the same run;
* ``disk_synthesize(prob)``: certified γ, achieved norm and its kind, time, or
  the error message.

``route="auto"`` is "direct" up to 33 followers (100 states), then "platoon"
for the equal-weight platoon, "periodic" for the ring and "sparse" for the
others (its upper end from
the level-set test up to 1,200 states); so the auto result is the direct row
or the route's row of the table.
The N = 10⁴ cases of a family are not run when its N = 1,000 case took more
than `SKIP_AFTER_S`.  Also: the platoon's exact norms (direct route) for 5-100
cars and the per-link norm ``link_norms(prob, F)[0]["norm"]``.

Usage::

    .venv/bin/python benchmarks/bench_directed.py --json directed.json --write
    .venv/bin/python benchmarks/bench_directed.py --from-json directed.json --write
    .venv/bin/python benchmarks/bench_directed.py --quick
"""

import argparse
import datetime
import json
import os
import time

import numpy as np

from _isolate import run_case
from common import F_PAPER, HERE, ht, machine

SIZES = (10, 100, 300, 1000, 10000)
QUICK_SIZES = (10, 100)
FAMILIES = ("platoon", "ring", "random")
#: the direct route (AB13DD on the stacked system) is run up to this many followers
DIRECT_MAX = 200
#: skip a family's N = 10⁴ cases when its N = 1,000 case took longer (s)
SKIP_AFTER_S = 120.0
#: wall-clock guard of one case (s), by size; 10⁴: 2 x the 60 s target + 10 s
GUARD_S = {10: 120, 100: 180, 300: 180, 1000: 300, 10000: 130}
PLATOON_CARS = (5, 10, 25, 50, 100)
#: the large-scale route measured for each family (default "sparse"): the
#: equal-weight platoon has its own (Toeplitz) route, the ring pinned every 10
#: followers the Bloch route ("sparse" when it has no period: 10 followers, 1 pin)
LARGE_ROUTE = {"platoon": "platoon", "ring": "periodic"}
MARKER = "issue23"
TITLE = "## Directed follower graphs (issue 23)"


def directed_problem(family, n):
    """The paper's leader and weights on the directed graph `family` of `n` followers."""
    from hinf_tracking.directed import (directed_ring_adjacency, platoon_adjacency,
                                        random_directed_adjacency)

    if family == "platoon":
        adj = platoon_adjacency(n)
    elif family == "ring":
        adj = directed_ring_adjacency(n, n_pins=max(1, n // 10))
    else:
        adj = random_directed_adjacency(n, in_degree=3, seed=0)
    return ht.paper_example().replace(adjacency=adj, require_undirected=False)


def norm_case(family, n, route):
    """`directed_network_norm` of the printed F on one graph, timed (a child process)."""
    from hinf_tracking.directed import cyclic_period

    prob = directed_problem(family, n)
    if route == "periodic" and cyclic_period(prob.D_breve) is None:
        route = "sparse"
    t = time.perf_counter()
    res = ht.directed_network_norm(prob, F_PAPER, route=route)
    sec = time.perf_counter() - t
    return {"family": family, "n": n, "route": res.route, "kind": res.kind,
            "lower": res.lower, "upper": res.upper, "width": res.relative_width,
            "fpeak": res.fpeak, "evaluations": res.evaluations, "seconds": sec,
            "upper_from": res.upper_from}


def design_case(family, n):
    """`disk_synthesize` on one graph: certified γ, achieved norm, time, or the error."""
    prob = directed_problem(family, n)
    t = time.perf_counter()
    try:
        des = ht.disk_synthesize(prob)
    except Exception as exc:                         # noqa: BLE001 (reported in the table)
        return {"family": family, "n": n, "seconds": time.perf_counter() - t,
                "error": f"{type(exc).__name__}: {exc}"[:160]}
    return {"family": family, "n": n, "seconds": time.perf_counter() - t,
            "gamma": des.gamma, "achieved": des.achieved_gamma,
            "achieved_kind": des.achieved.kind, "achieved_upper": des.achieved.upper,
            "achieved_route": des.achieved.route}


def platoon_case():
    """Exact platoon norms (direct route) for `PLATOON_CARS` and the per-link norm."""
    from hinf_tracking.directed import link_norms

    rows = []
    for cars in PLATOON_CARS:
        prob = directed_problem("platoon", cars)
        t = time.perf_counter()
        res = ht.directed_network_norm(prob, F_PAPER, route="direct")
        rows.append({"cars": cars, "norm": res.lower, "seconds": time.perf_counter() - t})
    link = link_norms(directed_problem("platoon", 10), F_PAPER)[0]["norm"]
    return {"rows": rows, "link_norm": float(link)}


def _guarded(target, n, **kw):
    return run_case(f"bench_directed:{target}", GUARD_S.get(n, 300), n=n, **kw)


def _family(family, sizes, log):
    """Every case of one graph family, with the N = 10⁴ skip rule."""
    out = []
    for n in sizes:
        prev = next((r for r in out if r["n"] == 1000), None)
        if n == 10000 and prev is not None and (
                prev["sparse"].get("timeout") or prev["sparse"].get("seconds", 0) > SKIP_AFTER_S):
            out.append({"n": n, "skipped": f"N = 1,000 took more than {SKIP_AFTER_S:.0f} s"})
            continue
        route = LARGE_ROUTE.get(family, "sparse")
        row = {"n": n, "sparse": _guarded("norm_case", n, family=family, route=route)}
        log(family, n, route, row["sparse"])
        if n <= DIRECT_MAX:
            row["direct"] = _guarded("norm_case", n, family=family, route="direct")
            log(family, n, "direct", row["direct"])
        row["design"] = _guarded("design_case", n, family=family)
        log(family, n, "design", row["design"])
        out.append(row)
    return out


def run(quick=False):
    """Every measurement of this section; a JSON-serialisable dict."""
    def log(family, n, what, res):
        print(f"  {family:8s} {n:6d} {what:7s} "
              f"{json.dumps({k: v for k, v in res.items() if k != 'upper_from'}, default=str)}",
              flush=True)

    sizes = QUICK_SIZES if quick else SIZES
    t0 = time.perf_counter()
    results = {"machine": machine(), "date": datetime.date.today().isoformat(),
               "quick": quick, "families": {}}
    for family in FAMILIES:
        results["families"][family] = _family(family, sizes, log)
    results["platoon"] = run_case("bench_directed:platoon_case", 600)
    results["total_s"] = time.perf_counter() - t0
    return results


def _t(sec):
    return "—" if sec is None else (f"{sec * 1e3:.1f} ms" if sec < 0.1 else f"{sec:.2f} s")


def _why(res):
    """Why a child returned no number: timeout, error or skip."""
    if res is None:
        return "not run"
    if res.get("timeout"):
        return f"timeout ({res['timeout_s']:.0f} s guard)"
    if "error" in res:
        return res["error"].replace("|", "/")
    return None


def _norm_cells(res):
    why = _why(res)
    if why:
        return [why, "—", "—", "—", "—", "—"]
    ends = (f"{res['lower']:.10g}" if res["kind"] == "exact"
            else f"[{res['lower']:.8g}, {res['upper']:.8g}]")
    return [res["route"], res["kind"], ends, f"{res['width']:.1e}",
            f"{res['evaluations']:,}", _t(res["seconds"])]


def _norm_table(fams):
    lines = ["| graph | followers | route | kind | norm or bracket | relative width | "
             "evaluations | time | direct (AB13DD) | direct time | direct / route | "
             "agree |",
             "| --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for family, rows in fams.items():
        for row in rows:
            n = f"{row['n']:,}"
            if "skipped" in row:
                lines.append(f"| {family} | {n} | not run: {row['skipped']} |"
                             + " — |" * 9)
                continue
            cells = _norm_cells(row["sparse"])
            d, s = row.get("direct"), row["sparse"]
            if d is None or _why(d):
                dcells = [_why(d) if d else "not run (> 200 followers)", "—", "—", "—"]
            else:
                ratio = (f"**{d['seconds'] / s['seconds']:.2g}×**" if not _why(s) else "—")
                agree = ("—" if _why(s) else f"{abs(s['lower'] - d['lower']) / d['lower']:.1e}"
                         + (" (in bracket)" if s["lower"] <= d["lower"] * (1 + 1e-9)
                            and d["lower"] <= s["upper"] * (1 + 1e-9) else " (OUTSIDE)"))
                dcells = [f"{d['lower']:.10g}", _t(d["seconds"]), ratio, agree]
            lines.append(f"| {family} | {n} | " + " | ".join(cells + dcells) + " |")
    return lines


def _design_table(fams):
    lines = ["| graph | followers | certified γ | achieved norm | achieved kind (route) | "
             "γ ≥ achieved | time |", "| --- | ---: | ---: | ---: | --- | --- | ---: |"]
    for family, rows in fams.items():
        for row in rows:
            n = f"{row['n']:,}"
            res = row.get("design")
            if "skipped" in row:
                lines.append(f"| {family} | {n} | not run: {row['skipped']} |" + " — |" * 4)
                continue
            why = _why(res)
            if why:
                lines.append(f"| {family} | {n} | {why} |" + " — |" * 3
                             + f" {_t(res.get('wall_s'))} |")
                continue
            ok = "yes" if res["gamma"] >= res["achieved"] * (1 - 1e-9) else "**no**"
            lines.append(f"| {family} | {n} | {res['gamma']:.6g} | {res['achieved']:.6g} | "
                         f"{res['achieved_kind']} ({res['achieved_route']}) | {ok} | "
                         f"{_t(res['seconds'])} |")
    return lines


def _row(fams, family, n):
    return next((r for r in fams.get(family, []) if r["n"] == n), None)


def _target_100(fams):
    parts, met = [], True
    for family in FAMILIES:
        row = _row(fams, family, 100)
        if row is None or _why(row["sparse"]) or _why(row.get("direct")):
            parts.append(f"{family}: not measured")
            met = False
            continue
        s, d = row["sparse"], row["direct"]
        ratio = d["seconds"] / s["seconds"]
        ok = s["kind"] == "exact" and ratio >= 50
        met &= ok
        parts.append(f"{family}: {s['kind']}, {ratio:.2g}×")
    return ("met" if met else "**not met**") + " (" + "; ".join(parts) + ")"


def _target_tight(fams, family, n, seconds=None):
    row = _row(fams, family, n)
    if row is None:
        return "**not met** (not run)"
    if "skipped" in row:
        return f"**not met** (not run: {row['skipped']})"
    s = row["sparse"]
    if _why(s):
        return f"**not met** ({_why(s)})"
    ok = s["kind"] == "exact" or s["width"] <= 1e-6
    if seconds is not None:
        ok &= s["seconds"] <= seconds
    return (("met" if ok else "**not met**")
            + f" ({s['kind']}, width {s['width']:.1e}, {_t(s['seconds'])})")


def _target_gamma(fams):
    done = [r["design"] for rows in fams.values() for r in rows
            if "design" in r and not _why(r["design"])]
    bad = [d for d in done if d["gamma"] < d["achieved"] * (1 - 1e-9)]
    total = sum(len(rows) for rows in fams.values())
    return (("met" if not bad else "**not met**")
            + f" in the {len(done)} of {total} cases where `disk_synthesize` returned a design")


def _targets(fams):
    return ["| target | measured |", "| --- | --- |",
            f"| N = 100: exact, ≥ 50× faster than the direct route | {_target_100(fams)} |",
            "| N = 10⁴ random digraph: exact or bracket ≤ 1e-6 relative in ≤ 60 s | "
            f"{_target_tight(fams, 'random', 10000, 60)} |",
            "| platoon: exact or bracket ≤ 1e-6 up to 1,000 cars | "
            f"{_target_tight(fams, 'platoon', 1000)} |",
            f"| any N: certified γ never below the achieved norm | {_target_gamma(fams)} |"]


def _platoon(res):
    why = _why(res)
    if why:
        return [f"Platoon table: {why}."]
    rows = res["rows"]
    lines = ["| cars | " + " | ".join(str(r["cars"]) for r in rows) + " |",
             "| --- |" + " ---: |" * len(rows),
             "| exact norm (direct) | " + " | ".join(f"{r['norm']:.4g}" for r in rows) + " |",
             "| time | " + " | ".join(_t(r["seconds"]) for r in rows) + " |"]
    growth = (rows[-1]["norm"] / rows[-2]["norm"]) ** (1 / (rows[-1]["cars"] - rows[-2]["cars"]))
    return lines + ["", f"Per-link norm `link_norms(prob, F)[0][\"norm\"]` (10 cars): "
                    f"{res['link_norm']:.6g}; growth per car from {rows[-2]['cars']} to "
                    f"{rows[-1]['cars']} cars: {100 * (growth - 1):.2f} %."]


def render(results):
    """The Markdown block of this section from a run's results."""
    fams = results["families"]
    out = [f"**Run of {results['date']}** on `{results['machine']}` "
           f"(`benchmarks/bench_directed.py`, {results['total_s'] / 60:.1f} min"
           + (", quick" if results.get("quick") else "") + ").", "",
           "### 23a. The network norm of the printed F (`directed_network_norm`, "
           "`route=\"sparse\"`; `\"platoon\"` for the platoon, `\"periodic\"` for the "
           "ring) against AB13DD on the stacked system", ""]
    out += _norm_table(fams) + ["", "### 23b. `disk_synthesize(prob)`", ""]
    out += _design_table(fams) + ["", "### 23c. Targets of the issue", ""]
    out += _targets(fams) + ["", "### 23d. Predecessor-following platoon, printed F", ""]
    return "\n".join(out + _platoon(results["platoon"]))


def write_readme(block, path=os.path.join(HERE, "README.md")):
    """Put `block` between this section's markers (the section is appended if missing)."""
    start, end = f"<!-- {MARKER}:start -->", f"<!-- {MARKER}:end -->"
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    if start not in text:
        text = text.rstrip("\n") + f"\n\n{TITLE}\n\n{start}\n{end}\n"
    head, rest = text.split(start, 1)
    tail = rest.split(end, 1)[1]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"{head}{start}\n{block}\n{end}{tail}")


def main(argv=None):
    """Command line: measure (or --from-json), print, optionally --json and --write."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="N = 10 and 100 only")
    p.add_argument("--json", default=None, help="write the raw results to this file")
    p.add_argument("--write", action="store_true", help="rewrite the README block")
    p.add_argument("--from-json", default=None, metavar="FILE", help="render a saved run")
    args = p.parse_args(argv)
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as fh:
            results = json.load(fh)
    else:
        print(f"machine: {machine()}", flush=True)
        results = run(args.quick)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(results, fh, indent=1, default=float)
    block = render(results)
    print(block)
    if args.write and not results.get("quick"):
        write_readme(block)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
