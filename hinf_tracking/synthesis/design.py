"""Results of the designs: :class:`Design` and the typed candidates behind it.

A :class:`Candidate` is one certified point at one γ, as passed between the
LMI routes, the γ search and :func:`hinf_tracking.synthesize`; a
:class:`Design` is what the user gets.  Both are immutable in spirit: a
Candidate is a frozen dataclass, and a Design's arrays are not shared with
any solver object.
"""

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Optional
import warnings
import weakref

import numpy as np

__all__ = ["Design", "Candidate"]


@dataclass(frozen=True)
class Candidate:
    """A certified gain at one γ (what each LMI route returns).

    Attributes
    ----------
    F : ndarray
    gamma : float
        The certified level.
    status : str
        The solver status of the accepted solve.
    norms : ndarray
        Exact mode norms of F (the certificate's last step).
    lmi_margin : float or None
        Normalised largest eigenvalue of the strict LMIs (< 0 when certified).
    P, V, eps : Theorem 2's variables (None for the spectrum route).
    details : mapping
        Route-specific data (read-only).
    """

    F: np.ndarray
    gamma: float
    status: str
    norms: np.ndarray
    lmi_margin: Optional[float] = None
    P: Optional[np.ndarray] = None
    V: Optional[np.ndarray] = None
    eps: Optional[float] = None
    details: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self):
        object.__setattr__(self, "details", MappingProxyType(dict(self.details)))

    def __reduce__(self):
        # the read-only mapping cannot be pickled: rebuild through the constructor
        return (Candidate, (self.F, self.gamma, self.status, self.norms, self.lmi_margin,
                            self.P, self.V, self.eps, dict(self.details)))

    def with_status(self, status, **details):
        """A copy with another status and extra details."""
        merged = dict(self.details, **details)
        return Candidate(self.F, self.gamma, status, self.norms, self.lmi_margin,
                         self.P, self.V, self.eps, merged)


class Design:
    """A certified estimator gain.

    Attributes
    ----------
    F : ndarray, shape (n*m0, m_y)
    gamma : float
        The certified bound, one meaning for every method: every mode (hence
        the network, Theorem 1) has ``‖T‖∞ <= gamma``, proven by a
        certificate.  For the LMI methods the certificate is the LMI solution
        re-checked in numpy (:mod:`hinf_tracking.synthesis.certificates`); for
        ``method="tune"`` it is the exact mode norms themselves (AB13DD), so
        ``gamma == achieved_gamma``.
    method : str
        "theorem2", "spectrum" or "tune".
    status : str
        The solver's status of the accepted solve, and how γ was found.
    mode_norms : ndarray
        Exact H∞ norm of every decoupled mode with this F.
    achieved_gamma : float
        ``max(mode_norms)``, the network's actual H∞ norm.
    P, V, eps : ndarray, ndarray, float or None
        Theorem 2's variables (None for other methods).
    p_norm, p_cond : float or None
        ``‖P‖₂`` and its condition number (largest over the P_i for spectrum).
    p_max : float or None
        The bound on the Lyapunov variables that was imposed.
    lmi_margin : float or None
        Largest eigenvalue of the strict LMI(s), normalised so that a
        certified design has ``lmi_margin < 0`` (``-λ_min`` for ≻ 0 LMIs).
    solve_time : float
        Wall-clock seconds spent in the design.
    iterations : int
        Number of feasibility solves.
    details : dict
        Method-specific data (G, W, P_i, the bisection history...).
    """

    def __init__(self, problem, F, gamma, method, status, norms, *, P=None, V=None,
                 eps=None, p_max=None, lmi_margin=None, solve_time=0.0, iterations=0,
                 details=None):
        set_ = object.__setattr__
        set_(self, "problem", problem)
        set_(self, "F", _readonly(np.array(F, dtype=float)))
        set_(self, "gamma", float(gamma))
        set_(self, "method", method)
        set_(self, "status", status)
        set_(self, "mode_norms", _readonly(np.array(norms, dtype=float)))
        set_(self, "achieved_gamma", float(np.max(self.mode_norms)))
        set_(self, "P", P)
        set_(self, "V", V)
        set_(self, "eps", None if eps is None else float(eps))
        set_(self, "p_max", p_max)
        set_(self, "lmi_margin", lmi_margin)
        set_(self, "solve_time", float(solve_time))
        set_(self, "iterations", int(iterations))
        set_(self, "details", MappingProxyType(dict(details or {})))
        mats = [P] if P is not None else list(self.details.get("P_i", []))
        if mats:
            set_(self, "p_norm", max(float(np.linalg.norm(M, 2)) for M in mats))
            set_(self, "p_cond", max(float(np.linalg.cond(M)) for M in mats))
        else:
            set_(self, "p_norm", None)
            set_(self, "p_cond", None)

    def __setattr__(self, name, value):
        raise AttributeError(f"Design is immutable: cannot set {name!r}. Use "
                             f"design.replace({name}=...) for a new Design")

    def __delattr__(self, name):
        raise AttributeError(f"Design is immutable: cannot delete {name!r}")

    def replace(self, **changes):
        """A new Design with `changes` (``F``, ``gamma``, ``status``, ``details``, ...).

        ``details`` replaces the whole mapping; pass ``details={**d.details, key:
        value}`` to add one entry.  ``mode_norms`` (spelled ``norms`` in the
        constructor) may be changed too; ``achieved_gamma``, ``p_norm`` and
        ``p_cond`` are recomputed.

        Examples
        --------
        >>> import hinf_tracking as ht
        >>> d = ht.tune(ht.paper_example(), ht.PAPER_PRINTED["F"], maxiter=5)
        >>> d2 = d.replace(status="reviewed", details={**d.details, "note": "ok"})
        >>> d2.status, d2.details["note"], d.status == "reviewed"
        ('reviewed', 'ok', False)
        """
        fields = self._fields()
        if "mode_norms" in changes:
            changes["norms"] = changes.pop("mode_norms")
        unknown = sorted(set(changes) - set(fields))
        if unknown:
            raise TypeError(f"Design.replace() got unknown fields {unknown}; expected some "
                            f"of {sorted(fields)}")
        fields.update(changes)
        return _design_from_fields(fields)

    def _fields(self):
        """The constructor's arguments that rebuild this design."""
        return dict(problem=self.problem, F=self.F, gamma=self.gamma, method=self.method,
                    status=self.status, norms=self.mode_norms, P=self.P, V=self.V,
                    eps=self.eps, p_max=self.p_max, lmi_margin=self.lmi_margin,
                    solve_time=self.solve_time, iterations=self.iterations,
                    details=dict(self.details))

    def __reduce__(self):
        # pickle and deepcopy rebuild through the constructor (the read-only
        # mapping of details cannot be pickled as it is)
        return (_design_from_fields, (self._fields(),))

    @property
    def lower_bound(self):
        """γ_single: a proven lower bound on the network norm of *any* gain.

        Every mode is one member of the output-injection family
        ``Â - L C̃``, so no F achieves less than ``inf_L ‖(Â - LC̃, B̂ω, C)‖∞``
        (:func:`hinf_tracking.synthesis.bounds.single_mode_lower_bound`, its proven
        ``lower`` end; computed once per problem).
        """
        return _lower_bound(self.problem)

    @property
    def best_lower_bound(self):
        """The tightest proven lower bound known for this problem: γ_single, or the
        optimum bracket's / network bound's lower end when
        :func:`~hinf_tracking.synthesis.optimality.with_optimality` computed one
        (the optimum's only when its box holds every stabilising gain)."""
        known = [self.lower_bound]
        optimum = self.details.get("optimum")
        if optimum is not None and optimum.get("box") == "stabilising":
            known.append(float(optimum["lower"]))     # a box's own bracket is not global
        if "network_bound" in self.details:
            known.append(float(self.details["network_bound"]["lower"]))
        return float(max(known))

    @property
    def optimality_ratio(self):
        """``achieved_gamma / lower_bound`` (>= 1; 1 would be optimal)."""
        lb = self.lower_bound
        return float(self.achieved_gamma / lb) if lb > 0 else float("inf")

    @property
    def optimality_gap(self):
        """Deprecated name of :attr:`optimality_ratio` (it is a ratio, not a gap)."""
        warnings.warn("Design.optimality_gap is deprecated: use Design.optimality_ratio "
                      "(the same number, achieved_gamma / lower_bound)", DeprecationWarning,
                      stacklevel=2)
        return self.optimality_ratio

    @property
    def spectral_radius(self):
        """Largest spectral radius over the modes: the slowest decay rate of the
        tracking error (the H∞ norm does not see modes that ω does not excite)."""
        from ..analysis.family import ModeFamily

        return float(np.max(ModeFamily(self.problem, self.F).spectral_radii()))

    def summary(self):
        """A dict of the headline numbers (JSON-friendly)."""
        return {"method": self.method, "gamma": self.gamma,
                "achieved_gamma": self.achieved_gamma, "status": self.status,
                "F": self.F.ravel().tolist(), "eps": self.eps, "p_norm": self.p_norm,
                "p_cond": self.p_cond, "p_max": self.p_max,
                "lmi_margin": self.lmi_margin, "solve_time": self.solve_time,
                "iterations": self.iterations,
                "spectral_radius": self.spectral_radius,
                "lower_bound": self.lower_bound, "optimality_ratio": self.optimality_ratio,
                "best_lower_bound": self.best_lower_bound,
                "optimum_bracket": (None if "optimum" not in self.details else [
                    self.details["optimum"]["lower"], self.details["optimum"]["upper"]]),
                "mode_norms": self.mode_norms.tolist()}

    def __repr__(self):
        return (f"Design(method={self.method!r}, gamma={self.gamma:.6g}, "
                f"achieved_gamma={self.achieved_gamma:.6g}, "
                f"F={np.array2string(self.F.ravel(), precision=5)}, "
                f"status={self.status!r})")




_LOWER_BOUNDS = weakref.WeakKeyDictionary()


def _readonly(arr):
    arr.flags.writeable = False
    return arr


def _lower_bound(problem):
    if problem not in _LOWER_BOUNDS:
        from .bounds import single_mode_lower_bound

        _LOWER_BOUNDS[problem] = float(single_mode_lower_bound(problem).lower)
    return _LOWER_BOUNDS[problem]


def design_from(problem, cand, method, *, p_max=None, solve_time=0.0, iterations=1):
    """The :class:`Design` of a certified :class:`Candidate`."""
    return Design(problem, cand.F, cand.gamma, method, cand.status, cand.norms, P=cand.P,
                  V=cand.V, eps=cand.eps, p_max=p_max, lmi_margin=cand.lmi_margin,
                  solve_time=solve_time, iterations=iterations, details=dict(cand.details))


def _design_from_fields(fields):
    """A Design from :meth:`Design._fields` (``replace`` and unpickling)."""
    fields = dict(fields)
    problem, F, gamma, method, status, norms = (fields.pop(k) for k in (
        "problem", "F", "gamma", "method", "status", "norms"))
    return Design(problem, F, gamma, method, status, norms, **fields)
