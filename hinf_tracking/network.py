"""The stacked network error system and its agreement with Theorem 1.

:class:`NetworkClosedLoop` is eq. (ErrorDynamics-2),

    ρ(k+1) = [I ⊗ Â - (I - D̆) ⊗ (F C̃)] ρ(k) + (I ⊗ B̂ω) ω(k),
    e(k)   = (I ⊗ C) ρ(k),

with the states ρ_2, ..., ρ_N stacked agent by agent.  Its H∞ norm can be
computed directly (AB13DD on the whole system, O((N n m0)^3)) or through the
decoupled modes (one eigen-decomposition of D̆ plus N-1 tiny norms).  The two
agree exactly when D̆ is symmetric (Theorem 1); on a directed follower graph
only the direct computation is valid.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ._validation import as_choice, as_gain
from .exceptions import TheoremNotApplicableError
from .family import ModeFamily
from .norms import _check_stability_tol, check_tol, hinfnorm_abcd

__all__ = ["NetworkClosedLoop", "Agreement"]


@dataclass(frozen=True)
class Agreement:
    """Per-mode norms against the direct network norm.

    Attributes
    ----------
    eigenvalues : ndarray
        λ_i of D̆, in the order of the modes.
    mode_norms, mode_fpeaks : ndarray
        Exact H∞ norm and peak frequency of each decoupled mode.
    max_mode_norm : float
    network_norm, network_fpeak : float
        AB13DD on the stacked Kronecker system.
    relative_gap : float
        ``|network_norm - max_mode_norm| / network_norm`` (0 when both are
        inf, inf when only one is).
    theorem1_applies : bool
        Whether D̆ is symmetric, so that the two must agree.
    """

    eigenvalues: np.ndarray
    mode_norms: np.ndarray
    mode_fpeaks: np.ndarray
    max_mode_norm: float
    network_norm: float
    network_fpeak: float
    relative_gap: float
    theorem1_applies: bool

    def agree(self, rtol=1e-6):
        """Whether the two views agree to `rtol`."""
        return self.relative_gap <= rtol


def relative_gap(a, b):
    """``|a - b| / max(|a|, |b|)``, 0 for two infinities, inf for one."""
    if np.isinf(a) and np.isinf(b):
        return 0.0
    if np.isinf(a) or np.isinf(b):
        return float("inf")
    scale = max(abs(a), abs(b))
    return 0.0 if scale == 0 else abs(a - b) / scale


class NetworkClosedLoop:
    """The network error dynamics for a given estimator gain F.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    stability_tol : float or None, optional
        Override of the stability rule of :mod:`hinf_tracking.norms`, used by
        both views (None: the resolved rule).

    Attributes
    ----------
    problem : TrackingProblem
    F : ndarray
    theorem1_applies : bool
        True when the follower graph is undirected (D̆ symmetric).
    family : ModeFamily
        The decoupled modes of this gain (AB13DD tolerance 1e-10).

    Notes
    -----
    The dense Kronecker system is only built when :attr:`system` (or the
    direct norm) is asked for; :attr:`A_sparse` gives the sparse state matrix.

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> net = ht.NetworkClosedLoop(prob, ht.PAPER_PRINTED["F"])
    >>> net.system.nstates
    12
    >>> bool(net.agreement().agree(1e-6))
    True
    """

    def __init__(self, problem, F, stability_tol=None):
        self.problem = problem
        self.F = as_gain(F, problem)
        self.stability_tol = _check_stability_tol(stability_tol)
        self.theorem1_applies = bool(problem.is_undirected)
        self._families = {}

    def family_at(self, tol=1e-10):
        """The :class:`ModeFamily` of this gain with AB13DD tolerance `tol` (cached)."""
        tol = check_tol(tol)
        if tol not in self._families:
            self._families[tol] = ModeFamily(self.problem, self.F, tol=tol,
                                             stability_tol=self.stability_tol)
        return self._families[tol]

    @property
    def family(self):
        """The :class:`ModeFamily` of this gain (AB13DD tolerance 1e-10)."""
        return self.family_at()

    @cached_property
    def A_sparse(self):
        """The network state matrix as a sparse CSR matrix."""
        prob = self.problem
        n1 = prob.n_followers
        eye = sp.identity(n1, format="csr")
        FC = self.F @ prob.C_tilde
        D = prob.D_breve if sp.issparse(prob.D_breve) else sp.csr_matrix(prob.D_breve)
        return (sp.kron(eye, prob.leader_A) - sp.kron(eye - D, FC)).tocsr()

    def _dense_matrices(self):
        prob = self.problem
        n1 = prob.n_followers
        eye = np.eye(n1)
        D = prob.D_breve.toarray() if sp.issparse(prob.D_breve) else prob.D_breve
        FC = self.F @ prob.C_tilde
        A = np.kron(eye, prob.leader_A) - np.kron(eye - D, FC)
        B = np.kron(eye, prob.B_hat_w)
        C = np.kron(eye, prob.C)
        return A, B, C, np.zeros((C.shape[0], B.shape[1]))

    @cached_property
    def system(self):
        """The stacked system of eq. (ErrorDynamics-2) as a ``control.StateSpace``.

        Named signals, with i the follower's node index (1..N-1): inputs
        ``w[i,j]``, outputs ``e[i,j]``, states ``rho[i,j]``, so that
        ``control.interconnect`` can connect it by name.
        """
        import control as ct

        prob = self.problem
        nodes = range(1, prob.N)
        names = [[f"{s}[{i},{j}]" for i in nodes for j in range(k)]
                 for s, k in (("w", prob.m_w), ("e", prob.p), ("rho", prob.order))]
        return ct.ss(*self._dense_matrices(), prob.dt, inputs=names[0], outputs=names[1],
                     states=names[2], name="network")

    @cached_property
    def modes(self):
        """The decoupled mode systems (see :func:`hinf_tracking.decoupled_modes`)."""
        return self.family.systems()

    def mode_norms(self, tol=1e-10, progress=None):
        """Exact norm and peak frequency of every mode (cached per `tol`)."""
        return self.family_at(tol).norms(progress=progress)

    def _direct(self, tol):
        tol = check_tol(tol)
        return hinfnorm_abcd(*self._dense_matrices(), self.problem.dt, tol,
                             self.stability_tol)

    def hinfnorm(self, method="auto", tol=1e-10, progress=None):
        """H∞ norm of the network, ``‖T_ωe‖∞``.

        Parameters
        ----------
        method : {"auto", "modes", "direct"}
            "modes" uses Theorem 1 (largest mode norm); "direct" runs AB13DD on
            the stacked system; "auto" is "modes" on an undirected follower
            graph and "direct" otherwise.
        tol : float
            AB13DD's relative accuracy.
        progress : bool or None
            Progress bar for the per-mode loop (see :func:`mode_norms`).

        Returns
        -------
        norm, fpeak : float

        Raises
        ------
        TheoremNotApplicableError
            ``method="modes"`` on a directed follower graph.
        """
        as_choice(method, "method", ("auto", "modes", "direct"))
        if method == "auto":
            method = "modes" if self.theorem1_applies else "direct"
        if method == "direct":
            return self._direct(tol)
        if not self.theorem1_applies:
            raise TheoremNotApplicableError(
                "method='modes' needs an undirected follower graph: Theorem 1 "
                "decouples the network through an orthogonal diagonalisation of "
                "D̆, which exists only when D̆ is symmetric. This graph has "
                "directed follower links, so the largest mode norm is not the "
                "network norm; use method='direct' (or 'auto')")
        norm, fpeak, _ = self.family_at(tol).network_norm(progress)
        return norm, fpeak

    def agreement(self, tol=1e-10):
        """Compare the per-mode norms with the direct network norm.

        Returns
        -------
        Agreement
        """
        norms, fpeaks = self.mode_norms(tol)
        net, fnet = self._direct(tol)
        mx = float(np.max(norms))
        return Agreement(eigenvalues=np.asarray(self.problem.eigenvalues),
                         mode_norms=norms, mode_fpeaks=fpeaks, max_mode_norm=mx,
                         network_norm=net, network_fpeak=fnet,
                         relative_gap=relative_gap(net, mx),
                         theorem1_applies=self.theorem1_applies)

    def __repr__(self):
        return f"NetworkClosedLoop({self.problem!r}, F={self.F.ravel().tolist()})"
