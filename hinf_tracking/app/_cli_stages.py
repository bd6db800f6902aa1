"""The stages of :func:`hinf_tracking.app.cli.run_pipeline`, each returning plain data.

:func:`check_options` checks every argument before anything is computed or
written, and :func:`check_out_dir` the output directory and the study's
store (:func:`check_study_store`); then each stage computes one part of the
pipeline and returns what
it found (the JSON-ready summaries, and the objects a later stage or the
renderer, :mod:`hinf_tracking.app._cli_render`, reads).  Nothing here prints.
The library functions are imported when a stage runs, so ``import
hinf_tracking.app.cli`` stays light.
"""

import os
import types
from collections.abc import Mapping

import numpy as np

from .budget import Limits, check_memory, simulation_bytes
from .._validation import (as_flag, as_path, as_positive_float, as_positive_int, as_radius,
                           as_shaped_array, as_str_choice)
from ..core.problem import as_gain, as_lambda_range, as_problem
from ..exceptions import InfeasibleError, InputTypeError, ParameterError, StudyStoreError

#: the keys of run_pipeline's ``robustness`` and ``study`` mappings
ROBUSTNESS_KEYS = {"k", "budget", "seed", "include_pinning"}
STUDY_KEYS = {"cases", "scheduler", "n_workers", "out", "csv", "gain"}
#: the files the pipeline writes in its output directory, besides the figures
RESULT_FILES = ("results.json", "mode_norms.csv", "link_failures.csv")


def figure_names(n):
    """The PNG files of :func:`save_figures` for a leader of `n` blocks.

    Parameters
    ----------
    n : int

    Returns
    -------
    list of str
    """
    return ([f"fig{1 + s}_theta{s}.png" for s in range(1, n + 1)]
            + [f"fig{n + 2}_tracking_error.png", f"fig{n + 3}_energy.png",
               "mode_sigmas.png", "norm_vs_lambda.png"])


def output_files(problem):
    """Every file name the pipeline may write in its output directory (not the study's).

    Parameters
    ----------
    problem : TrackingProblem

    Returns
    -------
    list of str
    """
    return list(RESULT_FILES) + figure_names(problem.n)


def _csv_of(out):
    """The study table's name that a spec derives from ``study.out``."""
    stem = out[:-len(".parquet")] if out.endswith(".parquet") else out
    return stem.rstrip("/\\") + ".csv"


def _check_study_paths(study, names):
    """The study's store and CSV must not be (or sit inside) one of `names`."""
    taken = {name.lower() for name in names}
    for key, path in (("out", study["out"]), ("csv", study["csv"])):
        first = os.path.normpath(path).replace("\\", "/").split("/")[0].lower()
        if first not in taken and first not in (".", ".."):
            continue
        if key == "out" or path == _csv_of(study["out"]):     # what a spec writes
            what = (f"spec key 'study.out' = {study['out']!r}" + (
                "" if key == "out" else f", whose table is written as {path!r},"))
        else:                                                   # run_pipeline(study=...)
            what = f"study['csv'] = {path!r}"
        raise ParameterError(
            f"{what} would overwrite the pipeline's own output {first!r} in out_dir: "
            "choose another name, e.g. \"study.parquet\". Nothing was written.")


def study_function(study, F=None):
    """The case function of the study stage.

    Parameters
    ----------
    study : dict
        The ``study`` options (``gain``).
    F : ndarray, optional
        The Theorem 2 gain, bound when ``study["gain"] == "design"``.

    Returns
    -------
    callable
        ``random_failure_case`` (the paper's F), or
        ``functools.partial(random_failure_case, F=F)``.
    """
    from functools import partial

    from .study import random_failure_case

    return partial(random_failure_case, F=F) if study["gain"] == "design" \
        else random_failure_case


def check_study_store(study, out_dir, F=None):
    """Check the study's store as ``run_study`` will, before the work that precedes it.

    The store must not be in use, every part must pass the checks of
    ``load_study``, and its parts must have been computed by the function this
    run will use (:func:`study_function`).  With ``gain = "design"`` and no
    `F` yet (before the design), the function is not checked: call again
    with the design's F, before anything is written.

    Parameters
    ----------
    study : dict
        The ``study`` options (``out``, ``gain``).
    out_dir : str
    F : ndarray, optional
        The Theorem 2 gain.

    Raises
    ------
    StudyStoreError
        The store is refused; the message says that nothing was written.
    """
    from .study import check_store

    fn = None if study["gain"] == "design" and F is None else study_function(study, F)
    try:
        check_store(os.path.join(out_dir, study["out"]), fn)
    except StudyStoreError as exc:
        raise StudyStoreError(
            f"{exc} (the store is spec key 'study.out' = {study['out']!r} in --out "
            f"{out_dir!r}). Nothing was written.") from None


def check_out_dir(opts):
    """Create the output directory and prove it writable, before any work.

    Parameters
    ----------
    opts : types.SimpleNamespace
        From :func:`check_options`.

    Raises
    ------
    OSError
        The directory cannot be created or written, or an output file that
        exists is a directory or read-only (``strerror`` says which).
    StudyStoreError
        The study's store exists and is refused (:func:`check_study_store`).
    """
    import tempfile

    os.makedirs(opts.out_dir, exist_ok=True)
    fd, probe = tempfile.mkstemp(dir=opts.out_dir, prefix=".hinf_tracking_probe_")
    os.close(fd)
    os.remove(probe)
    for name in output_files(opts.problem) + (
            [opts.study["csv"]] if opts.study is not None else []):
        path = os.path.join(opts.out_dir, name)
        if os.path.isdir(path) or (os.path.exists(path) and not os.access(path, os.W_OK)):
            raise OSError(13, f"{path} exists and cannot be overwritten (a directory, or "
                              "read-only)")
    if opts.study is not None:
        check_study_store(opts.study, opts.out_dir)


def _check_section(value, name, keys):
    """`value` as a dict with every key of `keys` (None stays None)."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise InputTypeError(f"{name} must be a mapping or None, got {type(value).__name__}")
    missing = sorted(keys - set(value))
    if missing:
        raise ParameterError(f"{name} must have the keys {sorted(keys)}; missing {missing}")
    return dict(value)


def _check_printed(printed):
    """`printed`: None, or a mapping with the keys the tables show."""
    if printed is None:
        return None
    if not isinstance(printed, Mapping):
        raise InputTypeError(f"printed must be a mapping or None, got "
                             f"{type(printed).__name__}")
    missing = [k for k in ("eigenvalues", "lambda0", "V", "F") if k not in printed]
    if missing:
        raise ParameterError(f"printed must have the keys 'eigenvalues', 'lambda0', "
                             f"'V' and 'F'; missing {missing}")
    return printed


def check_options(problem, out_dir, *, gamma, eps, optimise, steps, disturbance_steps,
                  theta0, disturbance, reference_F, printed, quiet, figures, radius,
                  lambda_range, robustness, study, max_memory=None, optimality_time=None):
    """Every argument of ``run_pipeline``, checked in the order of its signature.

    Parameters
    ----------
    problem, out_dir, gamma, eps, optimise, steps, disturbance_steps, theta0, \
disturbance, reference_F, printed, quiet, figures, radius, lambda_range, \
robustness, study, max_memory, optimality_time
        As :func:`hinf_tracking.app.cli.run_pipeline`.

    Returns
    -------
    types.SimpleNamespace
        The checked values under their argument names (``theta0`` an array,
        ``robustness`` and ``study`` dicts or None), and ``constraints``: the
        ``radius`` and ``lambda_range`` keywords of every ``synthesize`` call.

    Raises
    ------
    InputTypeError, DimensionError, NonFiniteError, ParameterError
        The first bad argument (a study store or CSV named like one of the
        pipeline's own files is one).
    BudgetError
        The simulations would need more than `max_memory` bytes.
    """
    problem = as_problem(problem)
    opts = types.SimpleNamespace(problem=problem)
    opts.out_dir = as_path(out_dir, "out_dir")
    opts.gamma = as_positive_float(gamma, "gamma", allow_none=True)
    opts.eps = as_positive_float(eps, "eps", allow_none=True)
    opts.optimise = as_flag(optimise, "optimise")
    opts.steps = as_positive_int(steps, "steps")
    opts.disturbance_steps = as_positive_int(disturbance_steps, "disturbance_steps")
    opts.theta0 = (np.ones(problem.order) if theta0 is None
                   else as_shaped_array(theta0, "theta0", [(problem.order,)],
                                        "(the leader's state, n*m0 entries)"))
    opts.disturbance = as_str_choice(disturbance, "disturbance", ("paper", "none"))
    opts.reference_F = (None if reference_F is None
                        else as_gain(reference_F, problem, "reference_F"))
    opts.printed = _check_printed(printed)
    opts.quiet = as_flag(quiet, "quiet")
    opts.figures = as_flag(figures, "figures")
    opts.radius = as_radius(radius, allow_none=True)
    opts.lambda_range = as_lambda_range(problem, lambda_range)
    opts.robustness = _check_section(robustness, "robustness", ROBUSTNESS_KEYS)
    opts.study = _check_section(study, "study", STUDY_KEYS)
    opts.constraints = {"radius": opts.radius, "lambda_range": opts.lambda_range}
    opts.optimality_time = as_positive_float(optimality_time, "optimality_time",
                                             allow_none=True)
    limits = Limits(max_memory=max_memory)
    check_memory(simulation_bytes(problem.n_followers, problem.order, problem.p, problem.m_w,
                                  opts.steps, opts.disturbance_steps), limits,
                 f"the trajectories of steps = {opts.steps} and disturbance_steps = "
                 f"{opts.disturbance_steps} ({problem.n_followers} followers)",
                 "lower steps or disturbance_steps")
    if opts.study is not None:
        _check_study_paths(opts.study, output_files(problem))
    return opts


def analyse(problem):
    """κ0, κ, the eigenvalues of D̆ (real parts), λ0 and detectability.

    Parameters
    ----------
    problem : TrackingProblem

    Returns
    -------
    dict
        ``kappa0``, ``kappa``, ``eigenvalues`` (array), ``lambda0``,
        ``detectable``.
    """
    ev = np.real(problem.eigenvalues)
    return {"kappa0": problem.kappa0, "kappa": problem.kappa, "eigenvalues": ev,
            "lambda0": problem.lambda0, "detectable": problem.is_detectable}


def design_theorem2(problem, gamma, eps, constraints):
    """The Theorem 2 design (the one simulated) and its summary with ``V``.

    Parameters
    ----------
    problem : TrackingProblem
    gamma, eps : float or None
        As ``synthesize``'s (None: minimised, optimised).
    constraints : dict
        ``radius`` and ``lambda_range`` for ``synthesize``.

    Returns
    -------
    design : Design
    summary : dict
        ``design.summary()`` and ``V`` (raveled).

    Raises
    ------
    InfeasibleError
        The LMIs have no certified solution.
    """
    from ..synthesis.methods import synthesize

    design = synthesize(problem, gamma=gamma, eps=eps, **constraints)
    summary = design.summary()
    summary["V"] = design.V.ravel().tolist()
    return design, summary


def optimal_designs(problem, first, gamma, constraints, optimality_time=None):
    """theorem2-optimal (when `gamma` was fixed), spectrum-optimal, then tune.

    Parameters
    ----------
    problem : TrackingProblem
    first : Design
        The Theorem 2 design.
    gamma : float or None
        The level of `first` (None: it already is theorem2-optimal).
    constraints : dict
        ``radius`` and ``lambda_range`` for ``synthesize``.
    optimality_time : float, optional
        Seconds for ``with_optimality`` on the tuned design (None: not run).

    Returns
    -------
    dict
        ``gains``: ``(label, F)`` of each new design; ``summaries``: the
        summary of `first` and of each new design (the tuned one last);
        ``infeasible``: ``(label, reason)`` of the runs that failed.
    """
    from ..synthesis.methods import synthesize
    from ..tuning.optimiser import tune

    runs = [("spectrum optimal", lambda: synthesize(problem, method="spectrum", **constraints))]
    if gamma is not None:          # otherwise the first design already is optimal
        runs.insert(0, ("theorem2 optimal", lambda: synthesize(problem, **constraints)))
    designs, gains, infeasible = [first], [], []
    for label, fn in runs:
        try:
            d = fn()
        except InfeasibleError as exc:
            infeasible.append((label, str(exc)))
            continue
        designs.append(d)
        gains.append((label, d.F))
    best = min(designs, key=lambda d: d.achieved_gamma)
    t = tune(problem, best.F)
    if optimality_time is not None:
        from ..synthesis.optimality import with_optimality

        t = with_optimality(t, time_limit=optimality_time)
    designs.append(t)
    gains.append(("tuned", t.F))
    return {"gains": gains, "summaries": [d.summary() for d in designs],
            "infeasible": infeasible}


def network_norms(problem, gains):
    """The per-mode norms and the direct network norm of each gain.

    Parameters
    ----------
    problem : TrackingProblem
    gains : list of (str, array)

    Returns
    -------
    list of (str, ndarray, float or None)
        ``(label, mode norms, network norm)``; the network norm is None above
        600 network states.
    """
    from ..analysis.network import NetworkClosedLoop

    rows = []
    for label, F in gains:
        net = NetworkClosedLoop(problem, F)
        norms, _ = net.mode_norms()
        direct = (net.hinfnorm("direct")[0] if problem.n_followers * problem.order <= 600
                  else None)
        rows.append((label, norms, direct))
    return rows


def simulate_runs(problem, design, steps, disturbance_steps, theta0, disturbance):
    """The undisturbed run from `theta0` and the run from rest under the disturbance.

    Parameters
    ----------
    problem : TrackingProblem
    design : Design
        Its ``F`` is simulated; its γ's are recorded.
    steps, disturbance_steps : int
    theta0 : ndarray
    disturbance : {"paper", "none"}

    Returns
    -------
    dict
        ``undisturbed`` and ``disturbed`` (Simulation objects) and ``entry``:
        the ``simulation`` record of results.json.
    """
    from ..simulation.agents import paper_disturbance, simulate

    F = design.F
    sim0 = simulate(problem, F, steps, theta0)
    w = paper_disturbance(problem, disturbance_steps) if disturbance == "paper" else None
    simw = simulate(problem, F, disturbance_steps, np.zeros(problem.order), disturbance=w)
    ratio = (float(np.sqrt(simw.energy_e[-1] / simw.energy_w[-1]))
             if simw.energy_w[-1] > 0 else None)
    entry = {
        "theta0": theta0.tolist(), "steps": steps,
        "tracking_error_initial": float(sim0.tracking_error[0]),
        "tracking_error_final": float(sim0.tracking_error[-1]),
        "disturbance_steps": disturbance_steps,
        "energy_e": float(simw.energy_e[-1]), "energy_w": float(simw.energy_w[-1]),
        "sqrt_energy_ratio": ratio, "achieved_gamma": design.achieved_gamma,
        "certified_gamma": design.gamma}
    return {"undisturbed": sim0, "disturbed": simw, "entry": entry}


def link_failure_run(problem, F, opts):
    """:func:`~hinf_tracking.robust.robustness.link_failures` of `F`.

    Parameters
    ----------
    problem : TrackingProblem
    F : ndarray
    opts : dict
        ``k``, ``budget``, ``seed``, ``include_pinning``.

    Returns
    -------
    LinkFailures
    """
    from ..robust.robustness import link_failures

    return link_failures(problem, F, opts["k"], budget=opts["budget"], seed=opts["seed"],
                         include_pinning=opts["include_pinning"], progress=False)


def study_run(F, opts, out_dir):
    """:func:`~hinf_tracking.app.study.run_study` of ``random_failure_case``.

    Parameters
    ----------
    F : ndarray
        The gain evaluated when ``opts["gain"] == "design"``.
    opts : dict
        The ``study`` options (``cases``, ``scheduler``, ``n_workers``,
        ``out``, ``gain``).
    out_dir : str
        The parquet store is ``out_dir/opts["out"]``.

    Returns
    -------
    dict
        ``frame`` (the DataFrame) and ``store`` (the store's path).
    """
    from .study import run_study

    fn = study_function(opts, F)
    store = os.path.join(out_dir, opts["out"])
    os.makedirs(os.path.dirname(store) or out_dir, exist_ok=True)
    kwargs = {} if opts["n_workers"] is None else {"n_workers": opts["n_workers"]}
    df = run_study(fn, opts["cases"], scheduler=opts["scheduler"], out=store,
                   progress=False, **kwargs)
    return {"frame": df, "store": store}


def save_figures(problem, design, sims, out_dir):
    """The paper's Figs. 2-6, the mode σ's and the norm against λ, as PNG files.

    Parameters
    ----------
    problem : TrackingProblem
    design : Design
        The simulated design (its F and γ's).
    sims : dict
        :func:`simulate_runs`'s.
    out_dir : str

    Returns
    -------
    list of str
        The paths written, in order.
    """
    from . import plots
    from ._cli_render import save_figure

    sim0, simw, F = sims["undisturbed"], sims["disturbed"], design.F
    plotted = [plots.plot_states(sim0, s) for s in range(1, problem.n + 1)]
    plotted += [plots.plot_tracking_error(sim0), plots.plot_energy(simw, design.achieved_gamma),
                plots.plot_mode_sigmas(problem, F, gamma=design.gamma),
                plots.plot_norm_vs_lambda(problem, F)]
    cplts = dict(zip(figure_names(problem.n), plotted))
    written = []
    for name, cplt in cplts.items():      # control.ControlPlot: save its .figure
        written.append(save_figure(cplt.figure, os.path.join(out_dir, name)))
    return written
