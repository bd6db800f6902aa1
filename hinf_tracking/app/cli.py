"""The ``hinf-tracking`` command (also ``python -m hinf_tracking``).

``hinf-tracking example [--out DIR]`` reproduces the paper's Section IV;
``hinf-tracking design SPEC [--out DIR]`` runs the same pipeline on a TOML or
JSON spec (schema in :mod:`hinf_tracking.app.spec` and the README).  Both print a
table, and write PNG figures, ``results.json`` and ``mode_norms.csv`` to DIR.
A spec's optional ``[constraints]`` (decay radius, λ range) are passed to every
synthesis; ``[robustness]`` adds ``link_failures.csv`` (the exact norm after
every k-link failure of the simulated Theorem 2 gain) and ``[study]`` a
parameter study of :func:`~hinf_tracking.app.study.random_failure_case` (a parquet
store and a CSV).

``hinf-tracking schema`` prints every key of a spec with its type, range,
unit and default (:mod:`hinf_tracking.app.schema`).

Before any work, ``design`` checks the spec against the schema (an unknown
key fails with "did you mean"), estimates what it would allocate and refuses
it above the limits (``--max-memory``, ``--max-cases``, ``--max-depth``; see
:mod:`hinf_tracking.app.budget`), checks that no study file would overwrite
one of the pipeline's own, and proves the output directory writable.  An
existing study store is checked as ``run_study`` would (not in use by another
run, every part sound, computed by the same case function: with ``study.gain
= "paper"`` before any work, with ``"design"`` as soon as the Theorem 2 gain
is known, before anything is written): a store written by another gain (the
other ``study.gain``, or a design under other constraints) is refused, exit 2,
never reused.  The study's table is followed by its one-line report (cases
skipped because already stored, run, failed), so a resume is visible.

A scheduler address in a spec's ``study.scheduler`` is refused unless
``--allow-remote-scheduler`` is given: a dask Client unpickles what the
scheduler sends back, so a spec from someone else could run their code
here.  Local clusters ("serial", "threads", "processes") are always allowed;
see :mod:`hinf_tracking.app.spec` for running a scheduler you trust.

Exit status: 0 on success, 2 for a bad spec, a refused size or study store or
bad arguments (one paragraph, no traceback, nothing written), 1 when the design itself
fails (for example an infeasible LMI).
"""

import argparse
import sys
import time

from ._cli_render import (fmt, render_text, results_record, write_link_failures_csv,
                          write_results, write_study_csv)
from ._cli_stages import (analyse, check_options, check_out_dir, check_study_store,
                          design_theorem2, link_failure_run, network_norms, optimal_designs,
                          save_figures, simulate_runs, study_run)
from ..exceptions import (BudgetError, HinfTrackingError, InfeasibleError, InputTypeError,
                          SpecError)
from .budget import DEFAULT_MAX_CASES, DEFAULT_MAX_DEPTH, DEFAULT_MAX_MEMORY, parse_size

__all__ = ["main", "run_pipeline"]


class _Progress:
    """Stage messages on stderr with elapsed time (silent with --quiet)."""

    def __init__(self, quiet, total):
        self.quiet, self.total, self.k = quiet, total, 0
        self.t0 = time.perf_counter()

    def __call__(self, text):
        self.k += 1
        if not self.quiet:
            print(f"[{self.k}/{self.total}] {text} ... "
                  f"({time.perf_counter() - self.t0:.1f} s elapsed)", file=sys.stderr,
                  flush=True)


def run_pipeline(problem, out_dir, *, gamma=1.0, eps=0.25, optimise=True, steps=3000,
                 disturbance_steps=600, theta0=None, disturbance="paper",
                 reference_F=None, printed=None, quiet=False, figures=True,
                 radius=None, lambda_range=None, robustness=None, study=None,
                 max_memory=None, optimality_time=None):
    """Analysis, design, simulation and figures for one problem.

    Parameters
    ----------
    problem : TrackingProblem
    out_dir : str or os.PathLike
        Created if missing and proved writable before any work; receives the
        PNG figures, results.json and mode_norms.csv.
    gamma, eps : float or None
        Level and ε of the Theorem 2 feasibility run (gamma None: minimise;
        eps None: optimised); positive when given.
    optimise : bool
        Also run theorem2-optimal, spectrum-optimal and tune.
    steps, disturbance_steps : int
        Lengths of the undisturbed run and of the run under the disturbance
        (positive).
    theta0 : array_like, shape (n*m0,), optional
        The leader's initial state (default: ones).
    disturbance : {"paper", "none"}
        The paper's disturbance, or none.
    reference_F : array_like, shape (n*m0, m_y), optional
        A gain to evaluate beside ours (the paper's printed F for the example).
    printed : mapping, optional
        The paper's printed numbers, shown beside the computed ones (keys
        ``eigenvalues``, ``lambda0``, ``V``, ``F``).
    quiet, figures : bool
        No progress messages on stderr; write the PNG figures.
    radius, lambda_range : float or (float, float), optional
        Passed to every ``synthesize`` call (see
        :func:`hinf_tracking.synthesize`); the tuned gain stays at least as
        fast as its certified start.
    robustness : dict, optional
        ``{"k": int, "budget": int or None, "seed": int or None,
        "include_pinning": bool}``: run
        :func:`~hinf_tracking.robust.robustness.link_failures` on the Theorem 2
        gain (the one simulated), print the table and write
        ``link_failures.csv``.
    study : dict, optional
        As :attr:`hinf_tracking.app.spec.SpecOptions.study`: run
        :func:`~hinf_tracking.app.study.run_study` of
        :func:`~hinf_tracking.app.study.random_failure_case` over ``cases``,
        storing the parquet parts in ``out_dir/out`` and the frame in
        ``out_dir/csv`` (neither named like the pipeline's own files).
    max_memory : int, optional
        Bytes the simulations may keep (default: 4 GiB), checked first.
    optimality_time : float, optional
        Seconds for :func:`~hinf_tracking.synthesis.optimality.with_optimality` on the tuned
        design (the certified optimum bracket, or the network lower bound);
        None: not computed, the table shows γ_single.

    Returns
    -------
    dict
        Everything written to results.json.

    Raises
    ------
    InputTypeError, DimensionError, NonFiniteError, ParameterError
        A bad argument (checked before anything is computed or written).
    BudgetError, OSError
        The simulations exceed `max_memory`; `out_dir` is not writable.
    StudyStoreError
        The study's store is refused: in use, a part fails a check, or written
        by another gain (checked before anything is written).
    InfeasibleError
        The Theorem 2 run has no certified solution.
    """
    import matplotlib

    matplotlib.use("Agg")
    opts = check_options(problem, out_dir, gamma=gamma, eps=eps, optimise=optimise,
                         steps=steps, disturbance_steps=disturbance_steps, theta0=theta0,
                         disturbance=disturbance, reference_F=reference_F, printed=printed,
                         quiet=quiet, figures=figures, radius=radius,
                         lambda_range=lambda_range, robustness=robustness, study=study,
                         max_memory=max_memory, optimality_time=optimality_time)
    check_out_dir(opts)                 # created and written to before any work
    progress = _Progress(opts.quiet, 4 + opts.optimise + opts.figures
                         + (opts.robustness is not None) + (opts.study is not None))
    run = _run_stages(opts, progress)
    results = results_record(opts.problem, run, opts)
    written = run["written"] + write_results(results, run, opts.out_dir)
    print(render_text(run, opts, written))
    return results


def _run_stages(opts, progress):
    """Run the stages in order, each announced by `progress`.

    Parameters
    ----------
    opts : types.SimpleNamespace
        From :func:`~hinf_tracking.app._cli_stages.check_options`.
    progress : _Progress

    Returns
    -------
    dict
        What the stages computed, keyed by stage (``analysis``, ``theorem2``,
        ``optimal``, ``norms``, ``simulation``, ``link_failures``, ``study``;
        the optional ones only when they ran), with ``F`` (the simulated
        Theorem 2 gain) and ``written`` (the files written so far: the
        link-failure and study tables, the figures).
    """
    problem, gamma, eps = opts.problem, opts.gamma, opts.eps
    if not problem.is_undirected:
        from ._cli_directed import directed_run

        return directed_run(opts, progress)
    run = {"written": []}
    progress("analysis: κ, D̆ and its eigenvalues")
    run["analysis"] = analyse(problem)
    progress("Theorem 2 LMI " + (f"at gamma={fmt(gamma)}" if gamma else "minimising gamma")
             + (f", eps={fmt(eps)}" if eps else ", eps optimised"))
    design, run["theorem2"] = design_theorem2(problem, gamma, eps, opts.constraints)
    run["F"] = design.F
    if opts.study is not None and opts.study["gain"] == "design":
        check_study_store(opts.study, opts.out_dir, design.F)     # before any file is written
    gains = [("our F (Theorem 2)", design.F)]
    if opts.reference_F is not None:
        gains.insert(0, ("paper's printed F", opts.reference_F))
    if opts.optimise:
        progress("optimal designs: theorem2 (bisection), spectrum, tune"
                 + (f", optimum bracket ({opts.optimality_time:g} s)"
                    if opts.optimality_time else ""))
        run["optimal"] = optimal_designs(problem, design, gamma, opts.constraints,
                                         opts.optimality_time)
        gains += run["optimal"]["gains"]
    progress("per-mode and network H∞ norms")
    run["norms"] = network_norms(problem, gains)
    progress("agent-level simulations")
    run["simulation"] = simulate_runs(problem, design, opts.steps, opts.disturbance_steps,
                                      opts.theta0, opts.disturbance)
    if opts.robustness is not None:
        progress(f"link failures (k = {opts.robustness['k']}) of the Theorem 2 F")
        run["link_failures"] = link_failure_run(problem, design.F, opts.robustness)
        run["written"].append(write_link_failures_csv(run["link_failures"], opts.out_dir))
    if opts.study is not None:
        progress(f"study: {len(opts.study['cases'])} random_failure_case runs "
                 f"({opts.study['scheduler']})")
        run["study"] = study_run(design.F, opts.study, opts.out_dir)
        run["written"] += write_study_csv(run["study"], opts.study, opts.out_dir)
    if opts.figures:
        progress("figures")
        run["written"] += save_figures(problem, design, run["simulation"], opts.out_dir)
    return run


def _size(text):
    """``--max-memory``: a size such as 8GiB, as bytes (a usage error otherwise)."""
    try:
        return parse_size(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _count(text):
    """``--max-cases``, ``--max-depth``: a positive integer (a usage error otherwise)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


_REMOTE_HELP = (
    "accept a scheduler address (tcp://host:port) in the spec's study.scheduler. Off by "
    "default: a dask Client unpickles what the scheduler sends back, so a spec naming "
    "someone else's scheduler could run their code here. Give it only for a scheduler you "
    "started on hosts you control (ideally over tls://); serial, threads and processes "
    "are always allowed")


def _design_parser(sub):
    de = sub.add_parser("design", help="run the pipeline on a TOML or JSON spec",
                        description="Run the same pipeline on a user's problem. The spec "
                        "schema is documented in the README ('Design specs'), in "
                        "examples/ring6.toml and by 'hinf-tracking schema'. Every size is "
                        "estimated and refused above its limit before anything is "
                        "allocated.")
    de.add_argument("spec", help="path to a .toml or .json spec file")
    de.add_argument("--max-memory", type=_size, default=DEFAULT_MAX_MEMORY, metavar="SIZE",
                    help="memory the dense graph, the simulations and each study case "
                         "may take, e.g. 8GiB (default: 4GiB)")
    de.add_argument("--max-cases", type=_count, default=DEFAULT_MAX_CASES, metavar="N",
                    help="study cases and link failures a spec may ask for "
                         f"(default: {DEFAULT_MAX_CASES})")
    de.add_argument("--max-depth", type=_count, default=DEFAULT_MAX_DEPTH, metavar="N",
                    help=f"brackets the spec file may nest (default: {DEFAULT_MAX_DEPTH})")
    de.add_argument("--allow-remote-scheduler", action="store_true", help=_REMOTE_HELP)
    return de


def _parser():
    p = argparse.ArgumentParser(
        prog="hinf-tracking",
        description="Distributed H-infinity leader-following tracking (Wen & Ugrinovskii, "
                    "CDC 2013): analysis, LMI design, simulation and figures.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    ex = sub.add_parser("example", help="reproduce the paper's Section IV example",
                        description="Reproduce Section IV: kappa, the eigenvalues of "
                        "D_breve, the Theorem 2 LMI at gamma=1, eps=0.25, the per-mode and "
                        "network norms of the paper's printed F and of ours, the optimal "
                        "designs, the simulations and the paper's figures.")
    de = _design_parser(sub)
    sub.add_parser("schema", help="print every key of a spec: type, range, unit, default",
                   description="Print the spec schema (hinf_tracking.app.schema): each "
                   "section and key with its type, range, unit, default and meaning.")
    for sp_ in (ex, de):
        sp_.add_argument("--out", default="hinf_tracking_out", metavar="DIR",
                         help="output directory for figures, results.json and "
                              "mode_norms.csv (default: ./hinf_tracking_out); checked "
                              "writable before any work")
        sp_.add_argument("--quiet", action="store_true", help="no progress messages")
        sp_.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
        sp_.add_argument("--no-optimise", action="store_true",
                         help="skip the optimal designs and tuning")
        sp_.add_argument("--optimality", type=float, default=None, metavar="SECONDS",
                         help="also bracket the optimum (branch and bound over F) or "
                              "bound it from below, for SECONDS (default: not run)")
    return p


def _design(args):
    """``hinf-tracking design``: the spec read, checked and budgeted, then the pipeline."""
    from .budget import Limits
    from .spec import load_spec, problem_from_spec

    limits = Limits(args.max_memory, args.max_cases, args.max_depth)
    problem, opts = problem_from_spec(load_spec(args.spec, max_depth=args.max_depth), limits,
                                      allow_remote_scheduler=args.allow_remote_scheduler)
    run_pipeline(problem, args.out, gamma=opts.gamma, eps=opts.eps,
                 optimise=opts.optimise and not args.no_optimise,
                 steps=opts.steps, disturbance_steps=opts.disturbance_steps,
                 theta0=opts.theta0, disturbance=opts.disturbance,
                 quiet=args.quiet, figures=not args.no_figures,
                 radius=opts.radius, lambda_range=opts.lambda_range,
                 robustness=opts.robustness, study=opts.study, max_memory=args.max_memory,
                 optimality_time=(args.optimality if args.optimality is not None
                                  else opts.optimality_time))


def main(argv=None):
    """Entry point of the ``hinf-tracking`` console script.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status (see the module docstring).

    Raises
    ------
    InputTypeError
        `argv` is not None or a list (or tuple) of strings.
    """
    if argv is not None and (not isinstance(argv, (list, tuple))
                             or not all(isinstance(a, str) for a in argv)):
        raise InputTypeError(f"argv must be None or a list of strings, got {argv!r}")
    args = _parser().parse_args(argv)
    if args.command == "schema":
        from .schema import describe

        print(describe())
        return 0
    try:
        if args.command == "example":
            from ..core.examples import PAPER_PRINTED, paper_example

            problem = paper_example()
            run_pipeline(problem, args.out, gamma=PAPER_PRINTED["gamma"],
                         eps=PAPER_PRINTED["eps"], optimise=not args.no_optimise,
                         reference_F=PAPER_PRINTED["F"], printed=PAPER_PRINTED,
                         quiet=args.quiet, figures=not args.no_figures,
                         optimality_time=args.optimality)
        else:
            _design(args)
    except SpecError as exc:
        print(f"hinf-tracking: invalid spec {args.spec!r}: {exc}. Nothing was written.",
              file=sys.stderr)
        return 2
    except InfeasibleError as exc:
        print(f"hinf-tracking: design failed: {exc}", file=sys.stderr)
        return 1
    except BudgetError as exc:
        print(f"hinf-tracking: refused before any work: {exc}.", file=sys.stderr)
        return 2
    except HinfTrackingError as exc:
        print(f"hinf-tracking: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:           # e.g. --out names an existing file
        print(f"hinf-tracking: cannot write the results to {args.out!r}: {exc.strerror}"
              if exc.strerror else            # not a file: e.g. no scheduler at an address
              f"hinf-tracking: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
