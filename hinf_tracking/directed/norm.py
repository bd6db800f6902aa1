"""The H∞ norm of the network on a directed follower graph.

On a directed graph the network norm does not decouple (the largest mode norm
can be far below it: a platoon amplifies the error car after car), so the
stacked system (13) itself is measured:

* ``route="direct"``: AB13DD on the dense stacked system (exact; O((N n m0)³),
  about 2 s at 100 followers and 30 s at 200 on this project's machine);
* ``route="sparse"``: the sparse stacked matrix, one sparse LU per frequency;
  the peak of σ_max(T(e^{jω})) is searched on a grid refined around its local
  maxima (evaluation-based large-scale H∞ norms: [1]_, [2]_).  Every value is an evaluation at a real frequency, so the largest is
  a proven **lower** end; the **upper** end is the disk certificate of
  :mod:`hinf_tracking.directed.disk` (a proof, but conservative).  The result
  is "exact" only when the two meet within `rtol`; otherwise an honest bracket.

Stability is decided first (:mod:`hinf_tracking.directed.stability`): an
unstable network has norm inf.

References
----------
.. [1] P. Benner and T. Mitchell, "Faster and more accurate computation of the
   H∞ norm via optimization", SIAM J. Sci. Comput. 40(5), 2018.
.. [2] N. Aliyev, P. Benner, E. Mengi, P. Schwerdtner and M. Voigt, "Large-scale
   computation of L∞-norms by a greedy subspace method", SIAM J. Matrix Anal.
   Appl. 38(4), 2017.
"""

import time
from dataclasses import dataclass

import numpy as np

from .._threads import single_threaded_blas
from .._validation import as_dt_value, as_positive_int, as_str_choice, as_tol
from ..analysis.stacked import stacked_matrices, stacked_state_matrix
from ..core.problem import as_gain, as_problem
from ..lti.norms import hinfnorm_abcd
from ._sparse_transfer import SparseTransfer, peak_search
from .stability import directed_stability

__all__ = ["DirectedNorm", "directed_network_norm", "MAX_DIRECT_STATES"]

#: the "auto" route is "direct" up to this many network states
MAX_DIRECT_STATES = 450


@dataclass(frozen=True)
class DirectedNorm:
    """The network norm on a directed graph, exact or bracketed.

    Attributes
    ----------
    kind : {"exact", "bracket"}
    lower, upper : float
        Proven ends (equal for "exact"; ``upper`` is inf without a certificate).
    fpeak : float
        Frequency of the largest value found (rad per time unit).
    route : {"direct", "sparse"}
    seconds : float
    evaluations : int
        Frequency evaluations (sparse route).
    upper_from : str
        What proves the upper end.
    stability : str
        How stability was decided.
    """

    kind: str
    lower: float
    upper: float
    fpeak: float
    route: str
    seconds: float
    evaluations: int
    upper_from: str
    stability: str

    @property
    def value(self):
        """The norm when exact; NaN for a bracket (never a bracket as one number)."""
        return self.lower if self.kind == "exact" else float("nan")

    @property
    def relative_width(self):
        """``(upper - lower) / upper`` (0 when exact)."""
        if self.kind == "exact":
            return 0.0
        return float((self.upper - self.lower) / self.upper) if np.isfinite(self.upper) \
            else float("inf")

    def summary(self):
        """One line: kind, ends, route, time."""
        ends = (f"{self.lower:.6g}" if self.kind == "exact"
                else f"[{self.lower:.6g}, {self.upper:.6g}]")
        return (f"directed network norm ({self.kind}) {ends} at {self.fpeak:.4g} rad; "
                f"route {self.route}, {self.seconds:.2f} s; upper end: {self.upper_from}; "
                f"stability: {self.stability}")


def _direct(problem, F, tol, t0):
    A, B, C, D = stacked_matrices(problem, F)
    value, fpeak = hinfnorm_abcd(A, B, C, D, problem.dt, tol)
    return DirectedNorm("exact", float(value), float(value), float(fpeak), "direct",
                        time.perf_counter() - t0, 0, "AB13DD on the stacked system",
                        "the stability rule on the stacked state matrix")


def _unstable(problem, F, stab, t0):
    """The norm of an unstable network: inf, at the angle of its worst pole."""
    mode = problem.leader_A - (1.0 - stab.worst_lambda) * F @ problem.C_tilde
    ev = np.linalg.eigvals(mode)
    pole = ev[int(np.argmax(np.abs(ev)))]
    return DirectedNorm("exact", float("inf"), float("inf"),
                        abs(float(np.angle(pole))) / as_dt_value(problem.dt), "sparse",
                        time.perf_counter() - t0, 0, "unstable", stab.how)


def _sparse(problem, F, rtol, t0, certify):
    from .certificate import disk_certificate

    stab = directed_stability(problem, F)
    if stab.stable is False:
        return _unstable(problem, F, stab, t0)
    cert = disk_certificate(problem, F) if (stab.stable is None or certify) else None
    transfer = SparseTransfer(stacked_state_matrix(problem, F), problem.B_hat_w, problem.C,
                              problem.n_followers)
    low, w = peak_search(transfer, rtol)      # a lower end even if the network is unstable
    if np.isnan(low):                         # every evaluation broke down: claim nothing
        low, w = 0.0, 0.0
    upper, source = float("inf"), "none (no disk certificate for this gain)"
    if cert is not None:
        upper, source = max(cert.gamma, low), (
            f"disk certificate (Theta {cert.disk.label}, centre {cert.disk.center:.4g}, "
            f"radius {cert.disk.radius:.4g}, cond(Theta) {cert.disk.cond:.3g})")
    kind = "exact" if upper <= low * (1 + rtol) else "bracket"
    if kind == "exact":
        upper = low
    if stab.stable:
        how = stab.how
    elif cert is not None:
        how = "the disk certificate (a strict Lyapunov function)"
    else:
        how = ("undecided: a strongly connected component is too large for its "
               "eigenvalues and no disk certificate exists (the upper end is inf)")
    return DirectedNorm(kind, float(low), float(upper), float(w) / as_dt_value(problem.dt),
                        "sparse", time.perf_counter() - t0, transfer.evaluations, source, how)


@single_threaded_blas
def directed_network_norm(problem, F, *, route="auto", rtol=1e-6, tol=1e-10,
                          max_direct_states=MAX_DIRECT_STATES, certify=True):
    """The H∞ norm of the stacked network (13) on any follower graph.

    Parameters
    ----------
    problem : TrackingProblem
        Directed or undirected follower graph (for an undirected one,
        :meth:`NetworkClosedLoop.hinfnorm` is faster: Theorem 1).
    F : array_like, shape (n*m0, m_y)
    route : {"auto", "direct", "sparse"}, optional
        "auto": "direct" up to `max_direct_states` network states, else
        "sparse" (module docstring).
    rtol : float, optional
        Relative accuracy of the sparse route's peak refinement, and the width
        under which its bracket counts as exact.
    tol : float, optional
        AB13DD's relative accuracy (direct route).
    max_direct_states : int, optional
    certify : bool, optional
        Sparse route: compute the disk certificate for the upper end (False:
        the upper end is inf unless stability needs the certificate).

    Returns
    -------
    DirectedNorm
        On the sparse route, when stability cannot be decided (a strongly
        connected component above
        :data:`~hinf_tracking.directed.stability.DENSE_BLOCK_MAX` and no disk
        certificate), a bracket with an infinite upper end: the evaluations
        are lower ends of the norm whether or not the network is stable.

    Raises
    ------
    ParameterError, InputTypeError
        A bad argument.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> from hinf_tracking.directed import platoon_adjacency
    >>> prob = ht.paper_example().replace(adjacency=platoon_adjacency(10),
    ...                                   require_undirected=False)
    >>> res = ht.directed_network_norm(prob, ht.PAPER_PRINTED["F"])
    >>> res.kind, res.route, round(res.value, 3)
    ('exact', 'direct', 0.89)
    """
    problem = as_problem(problem)
    F = as_gain(F, problem)
    as_str_choice(route, "route", ("auto", "direct", "sparse"))
    rtol = as_tol(rtol, "rtol")
    tol = as_tol(tol)
    max_direct_states = as_positive_int(max_direct_states, "max_direct_states")
    t0 = time.perf_counter()
    if route == "auto":
        route = "direct" if problem.n_followers * problem.order <= max_direct_states \
            else "sparse"
    if route == "direct":
        return _direct(problem, F, tol, t0)
    return _sparse(problem, F, rtol, t0, bool(certify))
