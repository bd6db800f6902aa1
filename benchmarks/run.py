"""Reproduce every figure in benchmarks/README.md with one command.

    .venv/bin/python benchmarks/run.py            # full run (several minutes)
    .venv/bin/python benchmarks/run.py --quick    # small sizes, a smoke test
    .venv/bin/python benchmarks/run.py --write    # also rewrite benchmarks/README.md's results
    .venv/bin/python benchmarks/run.py --from-json out.json --write   # re-render a saved run

Speeds are reported as ratios measured in the same run on the same machine
(these machines are shared and noisy); absolute times are given only where a
target is stated in seconds.
"""

import argparse
import datetime
import json
import os
import platform
import sys
import time
import tracemalloc

import numpy as np
import scipy.sparse as sp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import control as ct  # noqa: E402

import hinf_tracking as ht  # noqa: E402

F_PAPER = np.array(ht.PAPER_PRINTED["F"])


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"numpy {np.__version__}, control {ct.__version__}")


def ring(n_followers, pin_every=10, sparse=True):
    """Undirected ring of followers, every `pin_every`-th one pinned (weight 1)."""
    N = n_followers + 1
    i = np.arange(1, N)
    j = np.where(i == N - 1, 1, i + 1)
    rows = np.concatenate([i, j, i[::pin_every]])
    cols = np.concatenate([j, i, np.zeros_like(i[::pin_every])])
    A = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(N, N))
    if n_followers <= 2:
        A = sp.csr_matrix(np.minimum(A.toarray(), 1))
    return A if sparse else A.toarray()


def problem_on(adj):
    return ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], adj, [[1.0]],
                              0.15 * np.eye(3), h=0.2)


def timed(fn, repeat=1):
    best = np.inf
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def bench_modes_vs_direct(sizes):
    """NetworkClosedLoop.hinfnorm('modes') against control.linfnorm(.system)."""
    rows = []
    for nf in sizes:
        prob = problem_on(ring(nf, sparse=False))
        t_modes, (n_modes, _) = timed(
            lambda: ht.NetworkClosedLoop(prob, F_PAPER).hinfnorm("modes", progress=False),
            repeat=3)
        sys_ = ht.NetworkClosedLoop(prob, F_PAPER).system
        t_direct, (n_direct, _) = timed(lambda: ct.linfnorm(sys_))
        rows.append({"followers": nf, "modes_s": t_modes, "linfnorm_s": t_direct,
                     "ratio": t_direct / t_modes, "norm_modes": n_modes,
                     "norm_linfnorm": float(n_direct),
                     "rel_gap": abs(n_modes - n_direct) / n_direct})
        print(f"  {nf:6d} followers: modes {t_modes * 1e3:8.2f} ms, linfnorm "
              f"{t_direct:8.3f} s, ratio {t_direct / t_modes:9.1f}x, rel gap "
              f"{rows[-1]['rel_gap']:.1e}", flush=True)
    return rows


def bench_large(sizes):
    """Exact network norm through the modes on sparse rings, end to end."""
    rows = []
    for nf in sizes:
        adj = ring(nf)
        t_total, res = timed(lambda: _large_once(adj))
        build, eig, norms, nrm, unique = res
        rows.append({"followers": nf, "total_s": t_total, "build_s": build, "eig_s": eig,
                     "norms_s": norms, "unique_modes": unique,
                     "per_mode_ms": 1e3 * norms / unique, "norm": nrm})
        print(f"  {nf:6d} followers: total {t_total:6.2f} s (problem {build:.2f}, "
              f"eigenvalues {eig:.2f}, norms {norms:.2f}); {1e3 * norms / unique:.3f} ms "
              f"per mode; norm {nrm:.6g}", flush=True)
    return rows


def _large_once(adj):
    t0 = time.perf_counter()
    prob = problem_on(adj)
    t1 = time.perf_counter()
    ev = prob.eigenvalues
    t2 = time.perf_counter()
    net = ht.NetworkClosedLoop(prob, F_PAPER)
    nrm, _ = net.hinfnorm("modes", progress=False)
    t3 = time.perf_counter()
    unique = ht.modes.unique_eigenvalues(ev)[0].size
    assert "system" not in net.__dict__          # the dense system was never built
    return t1 - t0, t2 - t1, t3 - t2, nrm, unique


def bench_duplicates():
    """Equal eigenvalues are computed once: a star with equal pins has one λ."""
    nf = 5000
    N = nf + 1
    adj = sp.csr_matrix((np.ones(nf), (np.arange(1, N), np.zeros(nf))), shape=(N, N))
    prob = problem_on(adj)
    t, _ = timed(lambda: ht.NetworkClosedLoop(prob, F_PAPER).hinfnorm(progress=False))
    print(f"  star of {nf} equally pinned followers (1 distinct λ): {t * 1e3:.1f} ms")
    return {"followers": nf, "seconds": t}


def bench_components(count):
    """Connected components: `count` disjoint rings of 100 followers, each pinned."""
    blocks = [ring(100, pin_every=50)[1:, 1:] for _ in range(count)]
    F_blk = sp.block_diag(blocks)
    pins = sp.csr_matrix(ring(100, pin_every=50)[1:, :1])
    pin_col = sp.vstack([pins] * count)
    N = F_blk.shape[0] + 1
    adj = sp.bmat([[sp.csr_matrix((1, 1)), sp.csr_matrix((1, N - 1))],
                   [pin_col, F_blk]]).tocsr()
    prob = problem_on(adj)
    t_split, ev_split = timed(lambda: ht.topology.breve_eigenvalues(
        prob.D_breve, True, prob.components))
    t_whole, ev_whole = timed(lambda: np.linalg.eigvalsh(prob.D_breve.toarray()))
    print(f"  {len(prob.components)} components of 100: split {t_split * 1e3:.1f} ms, "
          f"one dense eigvalsh {t_whole * 1e3:.1f} ms, ratio {t_whole / t_split:.1f}x, "
          f"max diff {np.max(np.abs(ev_split - ev_whole)):.1e}")
    return {"components": len(prob.components), "split_s": t_split, "dense_s": t_whole,
            "ratio": t_whole / t_split}


def bench_synthesis():
    prob = ht.paper_example()
    rows = []
    t_paper, (n_paper, _) = timed(lambda: ht.NetworkClosedLoop(prob, F_PAPER).hinfnorm())
    radius = float(np.max(ht.ModeFamily(prob, F_PAPER).spectral_radii()))
    rows.append({"method": "paper's printed F", "certified": None, "achieved": n_paper,
                 "seconds": t_paper, "spectral_radius": radius})
    runs = [("theorem2, gamma=1, eps=0.25",
             lambda: ht.synthesize(prob, gamma=1.0, eps=0.25)),
            ("theorem2 optimal", lambda: ht.synthesize(prob)),
            ("theorem2 optimal, single SDP, eps=0.25",
             lambda: ht.synthesize(prob, eps=0.25, route="sdp")),
            ("theorem2 optimal, bisection, eps=0.25", lambda: ht.synthesize(prob, eps=0.25)),
            ("spectrum optimal", lambda: ht.synthesize(prob, method="spectrum"))]
    best = None
    for label, fn in runs:
        t, d = timed(fn)
        rows.append({"method": label, "certified": d.gamma, "achieved": d.achieved_gamma,
                     "seconds": t, "p_norm": d.p_norm, "spectral_radius": d.spectral_radius})
        if best is None or d.achieved_gamma < best.achieved_gamma:
            best = d
    t, d = timed(lambda: ht.tune(prob, best.F))
    rows.append({"method": "tuned (from the best LMI gain)", "certified": d.gamma,
                 "achieved": d.achieved_gamma, "seconds": t,
                 "spectral_radius": d.spectral_radius})
    for r in rows:
        cert = "-" if r["certified"] is None else f"{r['certified']:.4f}"
        print(f"  {r['method']:42s} certified {cert:>7s}  achieved {r['achieved']:.4f}  "
              f"{r['seconds']:.3f} s", flush=True)
    return rows


def chain_leader(order):
    """Lower-bidiagonal leader 0.5 I + 0.3 (sub-diagonal): every order is feasible.

    This family times the solver as the LMI grows.  Leaders with a marginal
    mode at the top of a long, weakly coupled chain (diag from 1 down, small
    sub-diagonal) make Theorem 2 infeasible for every gamma from order 6 to 24
    on, because the marginal state is seen through θ_n only as 0.3^(order-1).
    """
    return 0.5 * np.eye(order) + np.diag(np.full(order - 1, 0.3), -1)


def bench_synthesis_order(orders):
    rows = []
    for order in orders:
        prob = ht.TrackingProblem(chain_leader(order), 1, [[0.5]], [[1.0]],
                                  ht.PAPER_ADJACENCY, [[1.0]], 0.15 * np.eye(order), h=0.2)
        try:
            t_opt, d_opt = timed(lambda: ht.synthesize(prob, eps=0.25, rtol=1e-2))
        except ht.InfeasibleError as exc:
            print(f"  n*m0 = {order:3d}: Theorem 2 infeasible ({str(exc)[:80]}...)")
            rows.append({"order": order, "infeasible": True})
            continue
        g_fix = 1.2 * d_opt.gamma
        t_fix, _ = timed(lambda: ht.synthesize(prob, gamma=g_fix, eps=0.25))
        rows.append({"order": order, "feasibility_s": t_fix, "bisection_s": t_opt,
                     "solves": d_opt.iterations, "gamma": d_opt.gamma,
                     "achieved": d_opt.achieved_gamma})
        print(f"  n*m0 = {order:3d}: one certified feasibility solve (gamma = "
              f"{g_fix:.4g}) {t_fix:.3f} s, gamma bisection {t_opt:.2f} s "
              f"({d_opt.iterations} solves), certified {d_opt.gamma:.4g}, achieved "
              f"{d_opt.achieved_gamma:.4g}", flush=True)
    return rows


def bench_synthesis_large(nf):
    # every follower pinned: with sparser pinning λ0 -> 1 and Theorem 2 is
    # infeasible for every gamma (see the README), which is not what is timed here
    adj = ring(nf, pin_every=1)
    prob = problem_on(adj)
    t_lam, lam0 = timed(lambda: prob.lambda0)
    assert "eigenvalues" not in prob.__dict__       # λ0 by sparse Lanczos only
    t, d = timed(lambda: ht.synthesize(prob, eps=0.25, rtol=1e-2))
    print(f"  theorem2 (gamma minimised, eps=0.25) on {nf} followers: λ0 = {lam0:.6f} by "
          f"the sparse extreme-eigenvalue path (no dense N x N) in {t_lam:.2f} s; design {t:.2f} s ({d.iterations} solves, every "
          f"accepted one certified by the exact norms of all modes); certified "
          f"{d.gamma:.4g}, achieved {d.achieved_gamma:.4g}")
    return {"followers": nf, "lambda0_s": t_lam, "seconds": t, "solves": d.iterations,
            "certified": d.gamma, "achieved": d.achieved_gamma}


def naive_simulation(prob, F, steps, theta0, w):
    """Reference: one Python loop over agents inside the time loop."""
    n, m0, nf = prob.n, prob.m0, prob.n_followers
    k_z = (n - 1) * m0
    Ah = prob.leader_A
    adj = sp.csr_matrix(prob.adjacency)
    x = np.zeros((nf, m0))
    z = np.zeros((nf, k_z))
    theta = np.asarray(theta0, float)
    for k in range(steps):
        y = x @ prob.E.T
        xn, zn = np.empty_like(x), np.empty_like(z)
        for i in range(nf):
            row = adj.getrow(i + 1)
            eps = np.zeros(prob.m_y)
            for j, a in zip(row.indices, row.data):
                if j == 0:
                    eps += a * (y[i] - prob.E @ theta[k_z:])
                else:
                    eps += a * (y[i] - y[j - 1])
            eps /= prob.kappa
            u = (Ah[k_z:, k_z:] - prob.follower_A) @ x[i] + Ah[k_z:, :k_z] @ z[i] - F[k_z:] @ eps
            zn[i] = Ah[:k_z, k_z:] @ x[i] + Ah[:k_z, :k_z] @ z[i] - F[:k_z] @ eps
            xn[i] = prob.follower_A @ x[i] + u + prob.B_w @ w[k, i]
        x, z, theta = xn, zn, Ah @ theta
    return x


def bench_simulation(nf, steps, naive_steps):
    prob = problem_on(ring(nf))
    w_full = ht.paper_disturbance(prob, steps)
    tracemalloc.start()
    t_vec, sim = timed(lambda: ht.simulate(prob, F_PAPER, steps, np.ones(3),
                                           disturbance=w_full))
    peak_full = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    tracemalloc.start()
    t_sum, _ = timed(lambda: ht.simulate(prob, F_PAPER, steps, np.ones(3),
                                         disturbance=lambda k: w_full[k], store="summary"))
    peak_sum = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    t_naive, x_naive = timed(lambda: naive_simulation(prob, F_PAPER, naive_steps, np.ones(3),
                                                       w_full))
    short = ht.simulate(prob, F_PAPER, naive_steps, np.ones(3),
                        disturbance=w_full[:naive_steps])
    assert np.allclose(short.x[-1], x_naive, atol=1e-8 * max(1, np.abs(x_naive).max()))
    per_vec = t_vec / steps
    per_naive = t_naive / naive_steps
    print(f"  simulate {nf} followers x {steps} steps: {t_vec:.2f} s full "
          f"(peak {peak_full / 2**20:.0f} MiB), {t_sum:.2f} s summary-only "
          f"(peak {peak_sum / 2**20:.1f} MiB; the disturbance array itself is "
          f"{w_full.nbytes / 2**20:.0f} MiB); naive per-agent loop "
          f"{per_naive * 1e3:.1f} ms/step vs {per_vec * 1e3:.2f} ms/step: "
          f"{per_naive / per_vec:.0f}x", flush=True)
    return {"followers": nf, "steps": steps, "full_s": t_vec, "summary_s": t_sum,
            "peak_full_mib": peak_full / 2**20, "peak_summary_mib": peak_sum / 2**20,
            "naive_ms_per_step": per_naive * 1e3, "vector_ms_per_step": per_vec * 1e3,
            "ratio": per_naive / per_vec}


def _f(x, digits=4):
    return "—" if x is None else f"{x:.{digits}f}"


def render_markdown(r):
    """The results block of benchmarks/README.md, from one run's results."""
    out = [f"**Run of {r['date']}** on `{r['machine']}`.", ""]
    out += ["### 1. Exact network H∞ norm: modes against `control.linfnorm` on `.system`",
            "", "| followers | modes | linfnorm | ratio | relative gap of the two norms |",
            "| ---: | ---: | ---: | ---: | ---: |"]
    for x in r["modes_vs_direct"]:
        out.append(f"| {x['followers']} | {x['modes_s'] * 1e3:.2f} ms | {x['linfnorm_s']:.3f} s | "
                   f"{x['ratio']:.0f}× | {x['rel_gap']:.1e} |")
    out += ["", "### 2. Large sparse networks through the modes", "",
            "| followers | distinct modes | total | eigenvalues | mode norms | per distinct mode |",
            "| ---: | ---: | ---: | ---: | ---: | ---: |"]
    for x in r["large"]:
        out.append(f"| {x['followers']:,} | {x['unique_modes']:,} | {x['total_s']:.2f} s | "
                   f"{x['eig_s']:.2f} s | {x['norms_s']:.2f} s | {x['per_mode_ms']:.3f} ms |")
    d, c = r["duplicates"], r["components"]
    out += ["", "### 3. Equal eigenvalues and connected components", "",
            f"- A star of {d['followers']:,} equally pinned followers (one distinct λ): the "
            f"network norm in {d['seconds'] * 1e3:.1f} ms.",
            f"- {c['components']} disjoint pinned rings of 100 followers: spectrum by components "
            f"in {c['split_s'] * 1e3:.1f} ms against {c['dense_s'] * 1e3:.1f} ms for one dense "
            f"`eigvalsh`: **{c['ratio']:.0f}×**.", "",
            "### 4. Synthesis on the paper's example", "",
            "| design | certified γ | achieved γ | slowest mode \\|z\\| | time |",
            "| --- | ---: | ---: | ---: | ---: |"]
    for x in r["synthesis"]:
        out.append(f"| {x['method']} | {_f(x['certified'])} | {x['achieved']:.4f} | "
                   f"{_f(x.get('spectral_radius'))} | {x['seconds']:.3f} s |")
    out += ["", "### 5. Synthesis time as the leader's order grows", "",
            "| n·m0 | one certified feasibility solve | γ bisection | solves | "
            "ratio to n·m0 = 3 (feasibility) |", "| ---: | ---: | ---: | ---: | ---: |"]
    base = next((x["feasibility_s"] for x in r["synthesis_order"] if "feasibility_s" in x),
                None)
    for x in r["synthesis_order"]:
        if x.get("infeasible"):
            out.append(f"| {x['order']} | infeasible | — | — | — |")
        else:
            out.append(f"| {x['order']} | {x['feasibility_s']:.3f} s | {x['bisection_s']:.2f} s"
                       f" | {x['solves']} | {x['feasibility_s'] / base:.1f}× |")
    g = r["synthesis_large"]
    out += ["", f"### 6. Theorem 2 on {g['followers']:,} followers", "",
            f"λ0 from the sparse matrix in {g['lambda0_s']:.2f} s; the γ-minimising design "
            f"({g['solves']} solves, each accepted one certified by the exact norms of all "
            f"modes) in {g['seconds']:.2f} s: certified {g['certified']:.4f}, achieved "
            f"{g['achieved']:.4f}.", ""]
    m = r["simulation"]
    out += [f"### 7. Agent-level simulation, {m['followers']:,} followers x {m['steps']:,} steps",
            "", "| variant | time | peak traced memory |", "| --- | ---: | ---: |",
            f"| `store=\"full\"` | {m['full_s']:.2f} s | {m['peak_full_mib']:.0f} MiB |",
            f"| `store=\"summary\"`, disturbance as a callable | {m['summary_s']:.2f} s | "
            f"{m['peak_summary_mib']:.1f} MiB |",
            f"| naive per-agent loop | {m['naive_ms_per_step']:.1f} ms/step | — |", "",
            f"Vectorised against the naive loop: **{m['ratio']:.0f}×** per step "
            f"({m['vector_ms_per_step']:.2f} ms against {m['naive_ms_per_step']:.1f} ms)."]
    return "\n".join(out)


START, END = "<!-- results:start -->", "<!-- results:end -->"


def write_readme(results, path=os.path.join(HERE, "README.md")):
    """Replace the results block of benchmarks/README.md."""
    with open(path) as fh:
        text = fh.read()
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    with open(path, "w") as fh:
        fh.write(head + START + "\n" + render_markdown(results) + "\n" + END + tail)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes (smoke test)")
    p.add_argument("--json", default=None, help="write the raw results to this file")
    p.add_argument("--write", action="store_true",
                   help="rewrite the results block of benchmarks/README.md")
    p.add_argument("--from-json", default=None, metavar="FILE",
                   help="do not measure; render (and --write) the results of FILE")
    args = p.parse_args(argv)
    if args.from_json:
        with open(args.from_json) as fh:
            results = json.load(fh)
        print(render_markdown(results))
        if args.write:
            write_readme(results)
        return results
    q = args.quick
    results = {"date": datetime.date.today().isoformat(), "machine": machine(),
               "quick": q}
    print(f"machine: {results['machine']}\ndate: {results['date']}")
    print("\n[1] exact network norm: modes against control.linfnorm on .system")
    results["modes_vs_direct"] = bench_modes_vs_direct([10, 20] if q else [10, 50, 100, 120, 200])
    print("\n[2] large sparse networks through the modes")
    results["large"] = bench_large([500, 1000] if q else [1000, 2000, 5000, 10000])
    print("\n[3] duplicate eigenvalues and connected components")
    results["duplicates"] = bench_duplicates()
    results["components"] = bench_components(10 if q else 40)
    print("\n[4] synthesis on the paper's example")
    results["synthesis"] = bench_synthesis()
    print("\n[5] synthesis time as the leader's order grows (eps = 0.25)")
    results["synthesis_order"] = bench_synthesis_order([3, 6] if q else [3, 6, 12, 24])
    print("\n[6] theorem2 on a large sparse network")
    results["synthesis_large"] = bench_synthesis_large(1000 if q else 10000)
    print("\n[7] agent-level simulation")
    results["simulation"] = (bench_simulation(200, 100, 5) if q
                             else bench_simulation(10000, 1000, 3))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2, default=float)
    if args.write and not q:
        write_readme(results)
    return results


if __name__ == "__main__":
    main()
