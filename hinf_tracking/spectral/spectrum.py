"""A spectrum oracle for the symmetric matrix D̆ of large sparse follower graphs.

:class:`BreveSpectrum` answers three questions about the eigenvalues λ_i of
``D̆ = I - M / κ`` (``M = L_f + diag(c)``, see :mod:`hinf_tracking.core.topology`)
without ever forming D̆ densely when it is large:

* where the extreme eigenvalues are (:meth:`BreveSpectrum.extremes`, with an
  interval that contains each, and :meth:`BreveSpectrum.gap` for
  ``1 - λ_max`` to high *relative* accuracy),
* how many eigenvalues lie below a point or in an interval
  (:meth:`BreveSpectrum.count_below`, :meth:`BreveSpectrum.count_in`,
  :meth:`BreveSpectrum.inertia`), and
* every eigenvalue in a window (:meth:`BreveSpectrum.eigenvalues_in`).

D̆ is block diagonal up to a permutation, one block per follower component.
Each block gets a *route*:

``"dense"``
    At most ``dense_max`` rows (or dense input): LAPACK ``eigvalsh``.  All
    eigenvalues are known; counts are read off them.
``"banded"`` / ``"factor"``
    The block's LDLᵀ factor L in a fill-reducing (AMD) order holds at most
    ``fill_budget`` entries and costs at most ``flop_budget`` (``Σ c_k²``,
    c_k the column counts), both known from CHOLMOD's symbolic analysis
    *before* any numeric factorisation is attempted (when the counts cannot
    be read, the reverse Cuthill-McKee envelope, which bounds the fill in RCM
    order, is compared with ``fill_budget`` instead).  Graphs whose RCM
    bandwidth already says that a separator would fill more than
    ``fill_budget`` skip the symbolic analysis.  ``"banded"`` when, moreover,
    the RCM bandwidth is at most
    :data:`~hinf_tracking.core.topology.BANDED_EIG_MAX_BANDWIDTH`.  Counts are
    Sylvester inertias of LDLᵀ factorisations without pivoting (CHOLMOD's
    simplicial LDLᵀ through cvxopt, one ordering and one symbolic analysis for
    all shifts; when L ends in a dense block holding most of the work, as on
    expanders, that block by BLAS-3 dense LDLᵀ, ``_ldl_tail``); eigenvalues
    come from shift-invert Lanczos (ARPACK) and
    block shift-invert subspace iteration on the same factorisations,
    checked against the counts.  On 2-D geometric graphs L has O(N log N)
    entries (RCM's envelope grows as N^1.5).
``"matvec"``
    Everything else (expander-like graphs: Erdős–Rényi...), where a
    factorisation fills in.  Only products with D̆ are used: Lanczos at the
    ends of the spectrum, Chebyshev-filtered Lanczos inside.  Counting is not
    available (:meth:`~BreveSpectrum.count_below` raises).  A factorisation
    turned down by ``flop_budget`` alone is kept:
    :meth:`~BreveSpectrum.on_factor_route` counts with it.

What is proven, and how it is labelled
--------------------------------------
Every interval comes with a ``how`` text and a ``rigorous`` flag.

* A Ritz pair (θ, x), ``‖x‖ = 1``, ``r = ‖Ax - θx‖`` proves an eigenvalue in
  ``[θ - r, θ + r]``.  For k orthonormal Ritz vectors X with
  ``R = AX - XΘ``, Kahan's theorem gives k eigenvalues, *counted with
  multiplicity*, within ``‖R‖₂`` of the k Ritz values.  The residuals are
  computed in floating point; a rounding allowance of a few ``eps ‖A‖`` is
  added.  These bounds are labelled "residual".
* That a Ritz value is the *extreme* eigenvalue needs more: an inertia count
  (routes dense/banded/factor; for λ_max also the Collatz-Wielandt bounds
  ``min_i (My)_i / y_i <= μ_min(M) <= max_i (My)_i / y_i`` for y > 0, M being
  an M-matrix when D̆ >= 0, which need no count), or, on the matvec route, the Collatz-Wielandt
  bound ``λ_max = ρ(D̆) <= max_i (D̆ y)_i / y_i`` for any positive y (D̆ is
  entrywise nonnegative) and, for λ_min, the bound
  ``μ_max(M) <= ρ(|M|)`` (again Collatz-Wielandt, at the Perron vector of
  ``|M|``) together with Gershgorin's theorem.  ``ρ(|M|) = μ_max(M)`` for
  bipartite follower graphs; on Erdős–Rényi graphs, whose top eigenvector of
  M is localised, it is close (4e-6 in λ at 10⁵ followers), on denser ones
  less so.
* An inertia count from computed factors ``P A Pᵀ + E = L D Lᵀ`` without
  pivoting (P a symmetric permutation; E symmetric, since it is defined by
  the computed factors) is the exact count of the perturbed matrix
  ``A + PᵀEP``, with ``‖E‖₂ <= γ_{k+2} ‖|L| |D| |Lᵀ|‖₂`` (Higham, *Accuracy
  and Stability of Numerical Algorithms*, Thm. 9.3, for any order of the
  inner products; k = longest row of L, plus 2 for the dense tail's
  factorisation, whose products use the values before division).
  That bound is evaluated a posteriori with two sparse products and reported as the
  ``margin`` of :class:`Inertia`: the count is exact for every point farther
  than ``margin`` from all eigenvalues (Weyl).  The margin is small near the
  ends of the spectrum (the shifted matrix is nearly definite) and can grow
  for shifts deep inside a large spectrum (small pivots); it is always
  reported, never hidden.
* Dense ``eigvalsh`` is backward stable: the computed eigenvalues are exact
  for ``A + E``, ``‖E‖₂ <= p(n) eps ‖A‖``; ``p(n) = n`` is used (LAPACK's
  bound is a modest polynomial; this is the standard, not a proof).

Examples
--------
>>> import hinf_tracking.core.topology as top
>>> from hinf_tracking.core.graphs import ring_adjacency
>>> from hinf_tracking.spectral.spectrum import BreveSpectrum
>>> adj = ring_adjacency(3000, pin_weight=0.01)
>>> spec = BreveSpectrum.from_adjacency(adj, h=0.2, progress=False)
>>> spec.route
'banded'
>>> lo, hi = spec.extremes()
>>> hi.rigorous, hi.lo <= hi.value <= hi.hi < 1.0
(True, True)
>>> spec.count_in(-1.0, 1.0) == spec.n
True
"""

import copy

import numpy as np
import scipy.sparse as sp

from .._progress import wants_bar
from .._validation import (as_choice, as_positive_float, as_positive_int, as_progress,
                           as_scalar)
from ..core.topology import as_adjacency, d_breve, kappa0
from ..exceptions import ParameterError
from ._assembly import check_breve, component_labels, diagonal_blocks, factorised_blocks
from ._spectrum_types import (BlockInfo, Enclosure, Inertia, WindowEigenvalues,
                              combine_enclosures, joined_hows)

__all__ = ["BreveSpectrum", "Enclosure", "Inertia", "WindowEigenvalues", "BlockInfo",
           "ROUTES", "DENSE_MAX", "FILL_BUDGET", "FLOP_BUDGET"]

#: the routes, cheapest first
ROUTES = ("dense", "banded", "factor", "matvec")
#: blocks with at most this many rows are solved densely
DENSE_MAX = 2000
#: most entries of L (fill-reducing order, symbolic analysis) a factorisation may hold
FILL_BUDGET = 20_000_000
#: most work Σ c_k² (column counts c_k of L) of one factorisation
FLOP_BUDGET = 1e9

_MAX_WINDOW = 2000          # eigenvalues one Lanczos window may return


class BreveSpectrum:
    """Spectrum oracle for a symmetric D̆ = I - M/κ (see the module docstring).

    Parameters
    ----------
    D_breve : ndarray or scipy.sparse matrix
        Symmetric (N-1)x(N-1) matrix D̆, e.g. from
        :func:`hinf_tracking.core.topology.d_breve`.
    kappa : float
        The κ used to build D̆ (``M = κ (I - D̆)``).
    components : list of array_like, optional
        Follower components (0-based row indices of D̆), e.g. from
        :func:`hinf_tracking.core.topology.follower_components`; found from the
        sparsity pattern when omitted.
    dense_max : int
        Components with at most this many rows (and always those with fewer
        than 65) use dense ``eigvalsh``.
    fill_budget : int
        Largest number of entries of the LDLᵀ factor L (AMD order, from the
        symbolic analysis) of a block that may be factorised; larger blocks
        use the matvec route.  (When CHOLMOD's counts cannot be read, the
        reverse Cuthill-McKee envelope is compared with it instead.)
    flop_budget : float
        Largest ``Σ_k c_k²`` (c_k: column counts of L, the work of one
        factorisation) of a block that may be factorised.
    route : {None, "dense", "factor", "matvec"}
        Force a route for every block larger than `dense_max` (mostly for
        testing and comparison); None chooses per block as described in the
        module docstring.  Forcing "dense" on huge blocks is refused.
    progress : bool or None
        tqdm progress bars on the long phases; None shows them only when
        stderr is a terminal.

    Attributes
    ----------
    n : int
        Rows of D̆.
    route : str
        The costliest route among the blocks (one of :data:`ROUTES`).
    reason : str
        Why (one line per non-dense block).
    blocks : tuple of BlockInfo
    is_affordable : bool
        Whether exact counting is available (no block on the matvec route).

    Raises
    ------
    InputTypeError, DimensionError, NonFiniteError
        D̆ is not a finite real square matrix.
    ParameterError
        D̆ not symmetric, κ not positive, or `components` not a partition of
        the rows compatible with the sparsity of D̆.

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
    >>> D = np.array([[0.5, 0.25], [0.25, 0.5]])
    >>> spec = BreveSpectrum(D, kappa=4.0, progress=False)
    >>> spec.route, spec.count_below(0.5), spec.count_in(0.2, 0.8)
    ('dense', 1, 2)
    >>> [round(float(v), 12) for v in spec.eigenvalues_in(0.0, 1.0).values]
    [0.25, 0.75]
    """

    def __init__(self, D_breve, kappa, components=None, *, dense_max=DENSE_MAX,
                 fill_budget=FILL_BUDGET, flop_budget=FLOP_BUDGET, route=None,
                 progress=None):
        self.kappa = as_positive_float(kappa, "kappa")
        dense_max = as_positive_int(dense_max, "dense_max")
        fill_budget = as_positive_int(fill_budget, "fill_budget")
        flop_budget = as_positive_float(flop_budget, "flop_budget")
        if route is not None:
            as_choice(route, "route", ("dense", "factor", "matvec"))
        self._progress = wants_bar(as_progress(progress))
        mat = check_breve(D_breve)
        self.n = mat.shape[0]
        labels, count = None, 1          # dense input without components: one block
        if sp.issparse(mat) or components is not None:
            mat = sp.csr_matrix(mat)
            labels, count = component_labels(mat, components)
        if route == "dense" and self.n > 20 * DENSE_MAX:
            raise ParameterError(
                f"route='dense' needs a dense {self.n}x{self.n} matrix; expected "
                f"at most {20 * DENSE_MAX} rows for a forced dense route")
        self._set_blocks(diagonal_blocks(mat, labels, count, self.kappa, dense_max=dense_max,
                                         fill_budget=fill_budget, flop_budget=flop_budget,
                                         route=route, progress=self._progress))

    # --- construction helpers -------------------------------------------
    @classmethod
    def from_adjacency(cls, adjacency, h, **kw):
        """Build D̆, κ and the follower components from an adjacency matrix.

        Parameters
        ----------
        adjacency : array_like or scipy.sparse matrix
            Checked adjacency in the package convention (see
            :func:`hinf_tracking.core.topology.as_adjacency`); follower block
            symmetric.
        h : float
            The paper's constant h > 0; ``κ = κ0 + h``.
        **kw
            Passed to :class:`BreveSpectrum`.

        Returns
        -------
        BreveSpectrum

        Raises
        ------
        GraphError, DimensionError, ...
            From :func:`hinf_tracking.core.topology.as_adjacency`.

        Examples
        --------
        >>> from hinf_tracking.core.graphs import ring_adjacency
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> spec = BreveSpectrum.from_adjacency(ring_adjacency(5), 0.5, progress=False)
        >>> spec.n, spec.kappa
        (5, 3.5)
        """
        adj = as_adjacency(adjacency)
        h = as_positive_float(h, "h")
        return cls(d_breve(adj, h), kappa0(adj) + h, **kw)

    def on_factor_route(self):
        """This oracle with its matvec blocks factorised all the same, or None.

        A block whose factor fits `fill_budget` but exceeds `flop_budget` is
        on the matvec route with its analysed factorisation kept
        (``BlockInfo.factorisable``); for a caller that has weighed the cost
        (the route planner of ``network_norm``) this gives an oracle that
        counts with it.  None when no block is on the matvec route or one has
        no factorisation.
        """
        if self._on_factor is None and self.route == "matvec":
            blocks = factorised_blocks(self._blocks)
            if blocks is not None:
                other = copy.copy(self)
                other._set_blocks(blocks)
                self._on_factor = other
        return self._on_factor

    def _set_blocks(self, blocks):
        self._blocks = blocks
        self.blocks = tuple(b.info() for b in blocks)
        self.route = max((b.route for b in blocks), key=ROUTES.index)
        self.reason = "; ".join(f"{b.size} rows: {b.reason}" for b in self.blocks) or "empty"
        self.is_affordable = all(b.route != "matvec" for b in blocks)
        self._on_factor = None       # on_factor_route(), built on first use

    # --- queries --------------------------------------------------------
    def __repr__(self):
        return (f"BreveSpectrum(n={self.n}, kappa={self.kappa}, route={self.route!r}, "
                f"blocks={len(self.blocks)})")

    def extremes(self):
        """Enclosures of λ_min and λ_max.

        Returns
        -------
        (Enclosure, Enclosure)
            For λ_min and λ_max.  ``rigorous`` is True on every route (see the
            module docstring for the arguments); ``how`` names them.

        Examples
        --------
        >>> from hinf_tracking.core.graphs import ring_adjacency
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> spec = BreveSpectrum.from_adjacency(ring_adjacency(8), 0.5, progress=False)
        >>> lo, hi = spec.extremes()
        >>> bool(-1 < lo.value < hi.value < 1), hi.rigorous
        (True, True)
        """
        parts = [b.extremes() for b in self._blocks]
        lows = [p[0] for p in parts]
        highs = [p[1] for p in parts]
        lam_min = combine_enclosures(lows, np.argmin([e.value for e in lows]), min)
        lam_max = combine_enclosures(highs, np.argmax([e.value for e in highs]), max)
        return lam_min, lam_max

    def gap(self):
        """Enclosure of ``1 - λ_max = μ_min / κ``, to high relative accuracy.

        On the factorisation routes ``μ_min`` of ``M = κ (I - D̆)`` is computed
        directly (shift-invert at 0), so tiny gaps such as 1e-8 keep their
        relative accuracy.

        Returns
        -------
        Enclosure

        Examples
        --------
        >>> from hinf_tracking.core.graphs import ring_adjacency
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> adj = ring_adjacency(3000, pin_weight=1e-5)
        >>> g = BreveSpectrum.from_adjacency(adj, 0.2, progress=False).gap()
        >>> bool(1e-10 < g.lo <= g.value <= g.hi < 1e-8), g.width < 1e-13
        (True, True)
        """
        parts = [b.gap() for b in self._blocks]
        return combine_enclosures(parts, np.argmin([e.value for e in parts]), min)

    def _need_counts(self, what):
        if not self.is_affordable:
            big = [b for b in self.blocks if b.route == "matvec"]
            raise ParameterError(
                f"{what} needs an LDLᵀ factorisation, but {len(big)} block(s) are on "
                f"the matvec route (largest: {big[0].size} rows; {big[0].reason}); "
                "expected a factor L within fill_budget and flop_budget. Raise "
                "fill_budget= (memory ~ 16 bytes x entries of L) / flop_budget= or "
                "use eigenvalues_in / extremes, which need only matrix-vector "
                "products")

    def inertia(self, x):
        """Sylvester inertia of ``D̆ - x I`` (numbers of eigenvalues <, =, > x).

        Parameters
        ----------
        x : float

        Returns
        -------
        Inertia

        Raises
        ------
        ParameterError
            Some block is on the matvec route (no affordable factorisation).

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> spec = BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False)
        >>> i = spec.inertia(0.5)
        >>> (i.negative, i.zero, i.positive)
        (1, 2, 0)
        """
        x = as_scalar(x, "x")
        self._need_counts("inertia")
        neg = zero = pos = 0
        margin, hows = 0.0, []
        for b in self._blocks:
            n_, z_, p_, m_, how = b.inertia(x)
            neg, zero, pos = neg + n_, zero + z_, pos + p_
            margin = max(margin, m_)
            hows.append(how)
        return Inertia(neg, zero, pos, margin, joined_hows(hows))

    def count_below(self, x):
        """Number of eigenvalues of D̆ strictly below x, with multiplicity.

        Exact for D̆ whenever no eigenvalue lies within ``inertia(x).margin``
        of x.

        Parameters
        ----------
        x : float

        Returns
        -------
        int

        Raises
        ------
        ParameterError
            Some block is on the matvec route (no affordable factorisation).

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False).count_below(0.6)
        3
        """
        return self.inertia(x).negative

    def count_in(self, a, b):
        """Number of eigenvalues of D̆ in the closed interval ``[a, b]``.

        Parameters
        ----------
        a, b : float
            ``a <= b``.

        Returns
        -------
        int

        Raises
        ------
        ParameterError
            ``a > b``, or some block is on the matvec route.

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False).count_in(0.5, 0.5)
        2
        """
        a, b = _window(a, b)
        self._need_counts("count_in")
        at_b = self.inertia(b)
        return at_b.negative + at_b.zero - self.inertia(a).negative

    def eigenvalues_in(self, a, b, max_count=_MAX_WINDOW):
        """Every eigenvalue of D̆ in ``[a, b]``, with multiplicity.

        Parameters
        ----------
        a, b : float
            The window, ``a <= b``.
        max_count : int
            Most eigenvalues one sparse block may return (Lanczos cost grows
            with it); a larger exact count raises.

        Returns
        -------
        WindowEigenvalues
            ``complete`` is True only where inertia counts prove that nothing
            was missed (see :class:`WindowEigenvalues`); on the matvec route it
            is False and ``how`` says which Lanczos variant was used.

        Raises
        ------
        ParameterError
            ``a > b``, or the window holds more than `max_count` eigenvalues
            of a block.

        Examples
        --------
        >>> import numpy as np
        >>> from hinf_tracking.spectral.spectrum import BreveSpectrum
        >>> w = BreveSpectrum(np.diag([0.1, 0.5, 0.5]), 2.0, progress=False).eigenvalues_in(0.2, 1)
        >>> w.values.tolist(), w.count, w.complete
        ([0.5, 0.5], 2, True)
        """
        a, b = _window(a, b)
        max_count = as_positive_int(max_count, "max_count")
        vals, errs, hows = [], [], []
        count, complete = 0, True
        for blk in self._blocks:
            v, e, c, ok, how = blk.window(a, b, max_count)
            vals.append(v)
            errs.append(e)
            count = None if (count is None or c is None) else count + c
            complete = complete and ok
            hows.append(how)
        v = np.concatenate(vals) if vals else np.empty(0)
        e = np.concatenate(errs) if errs else np.empty(0)
        order = np.argsort(v, kind="stable")
        return WindowEigenvalues(v[order], e[order], count, complete, joined_hows(hows))


def _window(a, b):
    a, b = as_scalar(a, "a"), as_scalar(b, "b")
    if a > b:
        raise ParameterError(f"the window [a, b] must have a <= b, got a={a}, b={b}")
    return a, b
