"""The renderer of :func:`hinf_tracking.app.cli.run_pipeline`: text, JSON, CSV and PNG.

The stages (:mod:`hinf_tracking.app._cli_stages`) compute; the functions here
turn what they return into the printed tables, the ``results.json`` record,
the CSV files and the saved figures (:func:`save_figure`, at
:data:`FIGURE_DPI`), and nothing else: no synthesis, no simulation.
"""

import csv
import json
import os

import numpy as np

from ._study_results import report_line

#: the resolution of the figures the pipeline saves (dots per inch): a 7 x 4 in
#: figure is 1050 x 600 px, sharp on a slide
FIGURE_DPI = 150


def fmt(v, digits=4):
    """A number, a vector or None as the tables print it.

    Parameters
    ----------
    v : float, array_like or None
    digits : int, optional
        Significant digits.

    Returns
    -------
    str
        ``"-"`` for None, ``"inf"`` for infinity, ``"[a, b, ...]"`` for a
        vector (raveled), otherwise ``digits`` significant digits (in
        exponent notation below 1e-3).

    Examples
    --------
    >>> from hinf_tracking.app._cli_render import fmt
    >>> fmt(None), fmt(float("inf")), fmt(0.25), fmt(1.5e-4), fmt([1, 2.5])
    ('-', 'inf', '0.25', '1.5000e-04', '[1, 2.5]')
    """
    if v is None:
        return "-"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(fmt(x, digits) for x in np.ravel(v)) + "]"
    if np.isinf(v):
        return "inf"
    return f"{v:.{digits}g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.{digits}e}"


def table(rows, headers):
    """A left-aligned text table: the headers, a rule, then the rows.

    Parameters
    ----------
    rows : list of list
        The cells (any objects; printed with ``str``).
    headers : list of str

    Returns
    -------
    str
        The lines joined by newlines; columns are separated by two spaces.
    """
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(headers)]
    line = "  ".join(str(h).ljust(w) for h, w in zip(headers, widths))
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(str(c).ljust(w) for c, w in zip(r, widths)) for r in rows]
    return "\n".join(out)


def links_text(links):
    """``"pin 1-0, edge 2-3"``: failed links as the link-failure table prints them.

    Parameters
    ----------
    links : iterable of (int, int)
        ``(i, j)`` pairs; ``j == 0`` is a pinning link.

    Returns
    -------
    str

    Examples
    --------
    >>> from hinf_tracking.app._cli_render import links_text
    >>> links_text([(1, 0), (2, 3)])
    'pin 1-0, edge 2-3'
    """
    return ", ".join(f"{'pin' if j == 0 else 'edge'} {i}-{j}" for i, j in links)


def _constraint_note(radius, lambda_range):
    """``", constrained: ..."`` after the Theorem 2 title, or ``""``."""
    parts = []
    if radius is not None:
        parts.append(f"spectral radius < {fmt(radius)}")
    if lambda_range is not None:
        parts.append(f"lambda in [{fmt(lambda_range[0])}, {fmt(lambda_range[1])}]")
    return f", constrained: {'; '.join(parts)}" if parts else ""


# -- the printed sections ----------------------------------------------------
def _analysis_text(analysis, printed):
    """The Analysis table (κ, the eigenvalues, λ0), beside the paper's numbers."""
    rows = [["kappa0", fmt(analysis["kappa0"]), ""], ["kappa", fmt(analysis["kappa"]), ""],
            ["eigenvalues of D_breve", fmt(analysis["eigenvalues"]),
             fmt(printed["eigenvalues"]) if printed else ""],
            ["lambda0", fmt(analysis["lambda0"]), fmt(printed["lambda0"]) if printed else ""],
            ["(C_tilde, A_hat) detectable", str(analysis["detectable"]), ""]]
    return ["Analysis", table(rows, ["quantity", "computed", "paper prints" if printed else ""])]


def _theorem2_text(summary, printed, radius, lambda_range):
    """The Theorem 2 table (status, V, F, P, γ), beside the paper's numbers."""
    rows = [["LMI status", summary["status"], ""],
            ["V", fmt(summary["V"]), fmt(printed["V"]) if printed else ""],
            ["F = P^-1 V", fmt(summary["F"]), fmt(printed["F"]) if printed else ""],
            ["||P||_2, cond(P)", f"{fmt(summary['p_norm'])}, {fmt(summary['p_cond'])}", ""],
            ["certified gamma", fmt(summary["gamma"]), ""]]
    return ["\nTheorem 2 (LMIs (16)-(17))" + _constraint_note(radius, lambda_range),
            table(rows, ["quantity", "computed", "paper prints" if printed else ""])]


def _designs_text(optimal, gamma):
    """The failed optimal designs, then the table of every design."""
    lines = [f"\n{label}: infeasible ({reason})" for label, reason in optimal["infeasible"]]
    designs = optimal["summaries"]
    best = max(d.get("best_lower_bound", d["lower_bound"]) for d in designs)
    lines.append("\nDesigns (certified gamma: what the method proves; achieved: exact norm; "
                 f"lower bound for any gain: {fmt(best)}"
                 + ("" if best == designs[0]["lower_bound"] else
                    f", gamma_single {fmt(designs[0]['lower_bound'])}") + ")")
    for d in designs:
        if d.get("optimum_bracket"):
            lo, hi = d["optimum_bracket"]
            lines.append(f"the optimum over every gain is in [{fmt(lo, 6)}, {fmt(hi, 6)}] "
                         "(branch and bound over F)")
    rows = [[d["method"] + (" (gamma fixed)" if i == 0 and gamma is not None else ""),
             fmt(d["gamma"]), fmt(d["achieved_gamma"]), fmt(d["optimality_ratio"]),
             fmt(d["spectral_radius"], 6), f"{d['solve_time']:.3f}", fmt(d["F"])]
            for i, d in enumerate(designs)]
    lines.append(table(rows, ["method", "certified gamma", "achieved gamma",
                              "ratio (achieved / gamma_single)", "spectral radius",
                              "time (s)", "F"]))
    return lines


def _norms_text(norm_rows):
    """The table of the mode and network norms of every gain."""
    rows = [[label, fmt(norms), fmt(np.max(norms)), fmt(direct)]
            for label, norms, direct in norm_rows]
    return ["\nH-infinity norms (per mode in the order of the eigenvalues; network direct)",
            table(rows, ["gain", "mode norms", "max over modes", "network (direct)"])]


def _simulation_text(sim):
    """The table of the two simulations."""
    rows = [["E(0) -> E(%d), no disturbance" % sim["steps"],
             f"{fmt(sim['tracking_error_initial'])} -> {fmt(sim['tracking_error_final'])}"],
            ["sqrt(sum|e|^2 / sum|w|^2), paper's disturbance", fmt(sim["sqrt_energy_ratio"])],
            ["exact network norm (bound on that ratio)", fmt(sim["achieved_gamma"])],
            ["certified gamma", fmt(sim["certified_gamma"])]]
    return [f"\nSimulation ({sim.get('gain', 'our Theorem 2 F')})",
            table(rows, ["quantity", "value"])]


def _link_failures_text(res):
    """The link-failure table, the worst failure and the disconnecting ones."""
    lines = [f"\nLink failures of the Theorem 2 F ({res.coverage()}; nominal norm "
             f"{fmt(res.nominal_norm, 6)})"]
    rows = []
    for _, row in res.table.iterrows():
        flag = "DISCONNECTS followers " + ", ".join(map(str, row["unreachable"])) \
            if row["disconnects"] else ""
        if tuple(row["links"]) == tuple(res.worst_links):
            flag = (flag + "  " if flag else "") + "<- worst"
        rows.append([links_text(row["links"]), fmt(row["norm"], 6),
                     fmt(row["spectral_radius"], 6), fmt(row["kappa"]), flag])
    lines.append(table(rows, ["failed links", "norm", "spectral radius", "kappa", ""]))
    lines.append(f"worst link failure: {links_text(res.worst_links)} -> norm "
                 f"{res.worst_norm:.10g}")
    if res.n_disconnecting:
        lines.append(
            f"{res.n_disconnecting} of {res.n_evaluated} failures disconnect a follower "
            f"(norm inf); worst that keeps every follower reachable: "
            + ("none" if res.worst_connected_links is None else
               f"{links_text(res.worst_connected_links)} -> norm "
               f"{res.worst_connected_norm:.10g}"))
    return lines


def _study_text(df, opts):
    """The study's counts, its run report (what was skipped, run, failed) and its table,
    one row per case."""
    ok = df["status"] == "ok"
    lines = [f"\nStudy: random_failure_case over {len(df)} cases ({opts['scheduler']}, gain "
             f"{'ours' if opts['gain'] == 'design' else 'the paper F'}): {int(ok.sum())} ok, "
             f"{int((~ok).sum())} errors",
             report_line(df.attrs["study"])]
    case_cols = [c for c in df.columns if c in
                 {k for case in opts["cases"] for k in case}]
    rows = [[*(str(r[c]) for c in case_cols),
             fmt(r["nominal_norm"]) if r["status"] == "ok" else "-",
             fmt(r["norm"]) if r["status"] == "ok" else "-",
             str(r["disconnects"]) if r["status"] == "ok" else r["error"].split(" (at")[0]]
            for _, r in df.iterrows()]
    lines.append(table(rows, [*case_cols, "nominal norm", "norm after failures",
                              "disconnects / error"]))
    return lines


def _directed_text(directed):
    """The tables of the directed designs and norms."""
    lines = [f"\n{label}: failed ({reason})" for label, reason in directed["failed"]]
    lines.append("\nDirected follower graph: Theorem 1 does not apply (designs certified "
                 "by a disk and a local LMI, or by the exact norm of the stacked system)")
    rows = [[d["method"], fmt(d["gamma"]), fmt(d["achieved_gamma"]), d["achieved_kind"],
             fmt(d["link_norm"], 6), fmt(d["spectral_radius"], 6), f"{d['solve_time']:.2f}",
             fmt(d["F"])] for d in directed["designs"]]
    lines.append(table(rows, ["method", "certified gamma", "achieved", "kind",
                              "largest link norm", "spectral radius", "time (s)", "F"]))
    rows = [[r["gain"], r["kind"], fmt(r["lower"]), fmt(r["upper"]), r["route"],
             f"{r['seconds']:.2f}"] for r in directed["norms"]]
    lines.append("\nNetwork H-infinity norms (stacked system)")
    lines.append(table(rows, ["gain", "kind", "lower", "upper", "route", "time (s)"]))
    return lines


def _directed_norm_entry(rows):
    """The ``norms`` record of results.json for a directed run (finite numbers or None)."""
    return {r["gain"]: {k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                        for k, v in r.items() if k != "gain"} for r in rows}


def render_text(run, opts, written):
    """The text that :func:`~hinf_tracking.app.cli.run_pipeline` prints.

    Parameters
    ----------
    run : dict
        What the stages returned (the keys of
        :func:`hinf_tracking.app.cli.run_pipeline`'s stage loop).
    opts : types.SimpleNamespace
        The checked arguments (``printed``, ``gamma``, ``radius``,
        ``lambda_range``, ``study``).
    written : list of str
        The paths written, in order.

    Returns
    -------
    str
        The sections, one table each, then the "Wrote ..." line.
    """
    lines = _analysis_text(run["analysis"], opts.printed)
    if "directed" in run:
        lines += _directed_text(run["directed"])
    else:
        lines += _theorem2_text(run["theorem2"], opts.printed, opts.radius, opts.lambda_range)
    if "optimal" in run:
        lines += _designs_text(run["optimal"], opts.gamma)
    if run["norms"]:
        lines += _norms_text(run["norms"])
    lines += _simulation_text(run["simulation"]["entry"])
    if "link_failures" in run:
        lines += _link_failures_text(run["link_failures"])
    if "study" in run:
        lines += _study_text(run["study"]["frame"], opts.study)
    lines.append("\nWrote " + ", ".join(written))
    return "\n".join(lines)


# -- the results record and the files ----------------------------------------
def _link_failures_entry(res, F):
    """The ``link_failures`` record of results.json."""
    return {"k": res.k, "n_evaluated": res.n_evaluated, "n_total": res.n_total,
            "sampled": res.sampled, "seed": res.seed, "nominal_norm": res.nominal_norm,
            "worst_links": [list(link) for link in res.worst_links],
            "worst_norm": res.worst_norm, "n_disconnecting": res.n_disconnecting,
            "F": np.ravel(F).tolist()}


def _study_entry(study, opts, out_dir):
    """The ``study`` record of results.json."""
    df = study["frame"]
    ok = df["status"] == "ok"
    return {"n_cases": int(len(df)), "n_ok": int(ok.sum()), "out": study["store"],
            "csv": os.path.join(out_dir, opts["csv"])}


def results_record(problem, run, opts):
    """The dict written to ``results.json`` (and returned by ``run_pipeline``).

    Parameters
    ----------
    problem : TrackingProblem
    run : dict
        What the stages returned.
    opts : types.SimpleNamespace
        The checked arguments (``radius``, ``lambda_range``, ``robustness``,
        ``study``, ``out_dir``).

    Returns
    -------
    dict
        ``problem``, the analysis entries, ``theorem2``, ``constraints`` (when
        given), ``designs`` (when optimised), ``norms``, ``simulation``, then
        ``link_failures`` and ``study`` when they ran; in this order.
    """
    analysis = run["analysis"]
    results = {"problem": repr(problem)}
    results.update(kappa0=analysis["kappa0"], kappa=analysis["kappa"],
                   eigenvalues=analysis["eigenvalues"].tolist(),
                   lambda0=analysis["lambda0"], detectable=analysis["detectable"])
    if "directed" in run:
        results["directed"] = {k: v for k, v in run["directed"].items() if k != "norms"}
        results["norms"] = _directed_norm_entry(run["directed"]["norms"])
        results["simulation"] = run["simulation"]["entry"]
        return results
    results["theorem2"] = run["theorem2"]
    if opts.radius is not None or opts.lambda_range is not None:
        results["constraints"] = {"radius": opts.radius, "lambda_range": (
            None if opts.lambda_range is None else list(opts.lambda_range))}
    if "optimal" in run:
        results["designs"] = run["optimal"]["summaries"]
    results["norms"] = {label: norms.tolist() for label, norms, _ in run["norms"]}
    results["simulation"] = run["simulation"]["entry"]
    if "link_failures" in run:
        results["link_failures"] = _link_failures_entry(run["link_failures"], run["F"])
    if "study" in run:
        results["study"] = _study_entry(run["study"], opts.study, opts.out_dir)
    return results


def write_link_failures_csv(res, out_dir):
    """``link_failures.csv``: the table of a link-failure result, links as text.

    Parameters
    ----------
    res : LinkFailures
        From :func:`hinf_tracking.robust.robustness.link_failures`.
    out_dir : str

    Returns
    -------
    str
        The path written.
    """
    path = os.path.join(out_dir, "link_failures.csv")
    csv_tab = res.table.copy()
    csv_tab["links"] = csv_tab["links"].map(links_text)
    csv_tab["unreachable"] = csv_tab["unreachable"].map(lambda u: " ".join(map(str, u)))
    csv_tab.to_csv(path, index=False)
    return path


def write_study_csv(study, opts, out_dir):
    """The study's frame as CSV (``opts["csv"]`` in `out_dir`).

    Parameters
    ----------
    study : dict
        The study stage's ``{"frame", "store"}``.
    opts : dict
        The ``study`` options.
    out_dir : str

    Returns
    -------
    list of str
        The parquet store and the CSV, as written.
    """
    path = os.path.join(out_dir, opts["csv"])
    study["frame"].to_csv(path, index=False)
    return [study["store"], path]


def write_results(results, run, out_dir):
    """``results.json`` and ``mode_norms.csv`` (one row per gain, one column per λ).

    Parameters
    ----------
    results : dict
        From :func:`results_record`.
    run : dict
        What the stages returned (the eigenvalues and the mode norms).
    out_dir : str

    Returns
    -------
    list of str
        The two paths.
    """
    json_path = os.path.join(out_dir, "results.json")
    csv_path = os.path.join(out_dir, "mode_norms.csv")
    with open(json_path, "w") as fh:
        json.dump(results, fh, indent=2, default=float)
    with open(csv_path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["gain", *[f"lambda={x:.6g}" for x in run["analysis"]["eigenvalues"]]])
        for label, norms, _ in run["norms"]:
            wr.writerow([label, *[f"{x:.10g}" for x in norms]])
    return [json_path, csv_path]


def save_figure(figure, path, dpi=FIGURE_DPI):
    """Save a matplotlib figure as the pipeline does, then close it.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        For example ``cplt.figure`` of a :class:`control.ControlPlot`.
    path : str
        The file; its extension chooses the format (``.png``, ``.svg``...).
    dpi : float, optional
        Dots per inch of raster formats (default :data:`FIGURE_DPI`).

    Returns
    -------
    str
        `path`.

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from hinf_tracking.app._cli_render import save_figure
    >>> from PIL import Image
    >>> fig, ax = plt.subplots(figsize=(2, 1))
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = save_figure(fig, os.path.join(tmp.name, "f.png"))
    >>> [round(d) for d in Image.open(path).info["dpi"]]
    [150, 150]
    >>> tmp.cleanup()
    """
    import matplotlib.pyplot as plt

    figure.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(figure)
    return path
