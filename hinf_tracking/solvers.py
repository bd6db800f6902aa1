"""Solver plumbing for the LMI designs: PICOS at call time, options per problem.

cvxopt's global ``solvers.options`` (which PICOS clears and rewrites on every
solve) is saved and restored around each solve, so callers' settings are never
changed.  Every solve is timed and its status kept as a :class:`SolveRecord`.
"""

import contextlib
import time
from dataclasses import dataclass

import numpy as np

from .exceptions import InputTypeError, ParameterError, SolverNotInstalledError

__all__ = ["SolveRecord", "check_solver", "solve", "value", "margin", "CHECK_MARGIN"]

#: relative margin of the numpy re-check: λ_max(LMI) < -CHECK_MARGIN max(1, ‖P‖)
CHECK_MARGIN = 1e-9


@dataclass(frozen=True)
class SolveRecord:
    """One solver call: what was asked, what came back, how long it took.

    Attributes
    ----------
    gamma : float
        The level the problem was posed at (``inf`` for a stabilisability test).
    ok : bool
        Whether the solver returned a point (not yet certified).
    status : str
        PICOS's ``claimedStatus/problemStatus``, or the failure.
    seconds : float
        Wall-clock time of the solve.
    """

    gamma: float
    ok: bool
    status: str
    seconds: float


@contextlib.contextmanager
def cvxopt_options_preserved():
    """Restore cvxopt.solvers.options after PICOS has rewritten them."""
    try:
        import cvxopt.solvers as cvs
    except ImportError:
        yield
        return
    saved = dict(cvs.options)
    try:
        yield
    finally:
        cvs.options.clear()
        cvs.options.update(saved)


def check_solver(solver, options):
    """Check a PICOS solver name and per-problem options before any solve.

    Raises
    ------
    SolverNotInstalledError
        PICOS, or the named solver, is not installed.
    InputTypeError
        `solver` is not a string.
    ParameterError
        An unknown solver, or invalid options.
    """
    try:
        import picos
    except ImportError as exc:
        raise SolverNotInstalledError(
            "synthesize needs PICOS; install it with 'pip install picos'") from exc
    from picos.solvers import all_solvers

    known = ", ".join(sorted(all_solvers()))
    if not isinstance(solver, str):
        raise InputTypeError(f"solver must be one of PICOS's solvers ({known}), a string; "
                             f"got {type(solver).__name__} {solver!r}")
    if solver not in all_solvers():
        raise ParameterError(f"solver must be one of PICOS's solvers ({known}); "
                             f"got {solver!r}")
    if solver not in picos.available_solvers():
        raise SolverNotInstalledError(
            f"solver {solver!r} is known to PICOS but not installed here; installed: "
            f"{', '.join(picos.available_solvers()) or 'none'}")
    reserved = {"solver", "verbosity"}
    bad = reserved & set(options)
    if bad:
        raise ParameterError(f"solver options may not set {sorted(bad)}: they are fixed")
    try:
        picos.Options(**options)
    except Exception as exc:
        raise ParameterError(f"unknown or invalid solver option: {exc}") from None


def solve(pproblem, solver, options, gamma=float("nan")):
    """Solve a PICOS problem; return a :class:`SolveRecord` (never raises on
    solver failure: the record says what happened)."""
    import picos

    t0 = time.perf_counter()
    with cvxopt_options_preserved():
        try:
            sol = pproblem.solve(solver=solver, verbosity=0, **options)
        except picos.SolutionFailure as exc:
            return SolveRecord(gamma, False, f"no solution ({exc})",
                               time.perf_counter() - t0)
        except (ArithmeticError, ValueError, ZeroDivisionError) as exc:
            # cvxopt's conelp can raise 'math domain error' on these LMIs
            return SolveRecord(gamma, False, f"solver error: {type(exc).__name__}: {exc}",
                               time.perf_counter() - t0)
    status = f"{sol.claimedStatus}/{sol.problemStatus}"
    ok = sol.claimedStatus in ("optimal", "feasible") or sol.problemStatus == "feasible"
    return SolveRecord(gamma, bool(ok), status, time.perf_counter() - t0)


def value(x):
    """A PICOS variable's value as a 2-D float array."""
    return np.atleast_2d(np.array(x.value, dtype=float))


def margin(p_max):
    """The margin δ imposed on strict LMIs in the solver (twice the re-check's)."""
    return 2.0 * CHECK_MARGIN * max(1.0, p_max)


