"""σ_max of the stacked network's transfer matrix at one frequency, by sparse LU.

``T(z) = (I ⊗ C) (zI - A)⁻¹ (I ⊗ B̂ω)`` with A the sparse network matrix of
eq. (13).  One complex sparse LU of ``zI - A`` per frequency.  The LU orders
the columns by minimum degree on the pattern of ``M + Mᵀ`` and prefers the
diagonal pivots (SuperLU's symmetric mode, threshold 0.1): the diagonal 3 × 3
blocks ``zI - Â + FC̃`` are the large entries, and on the digraphs of
:mod:`hinf_tracking.directed.digraphs` this is 15-70× faster than the default
COLAMD order with partial pivoting, for about the same fill.

The largest singular value comes from

* the dense ``T(z)`` when it has at most `DENSE_COLUMNS` columns: the top
  eigenvector v of the Gram matrix ``T^H T``, and ``‖T v‖`` (exact to
  rounding);
* otherwise Golub-Kahan-Lanczos bidiagonalisation of T (two triangular
  solves per step, full reorthogonalisation, explicit restarts), warm-started
  from the Ritz vector of the previous frequency (:func:`peak_search`
  evaluates many nearby frequencies, where the vector changes little).  Its
  value is σ_max of the bidiagonal matrix, a Ritz value: ``T V = U B`` holds
  exactly, so it is ``‖T v‖`` for a unit vector v, never above σ_max(T) beyond
  rounding.  (ARPACK's complex ``svds`` needed more products and spent most of
  its time in ``znaupd`` itself.)

Small dense kernels run with one BLAS thread (:func:`~hinf_tracking._threads.small_dense`).
So every evaluation is a valid lower bound of the H∞ norm.
"""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._threads import small_dense

#: largest number of transfer-matrix columns for which T(z) is formed densely
DENSE_COLUMNS = 300
#: Krylov steps between restarts, restarts, and residual tolerance of the Lanczos route
KRYLOV_STEPS = 40
MAX_RESTARTS = 10
LANCZOS_TOL = 1e-7
#: poles found around each of the two largest grid maxima (:func:`_resonances`)
POLE_COUNT = 6
POLE_RESTARTS = 15
#: SuperLU options of the per-frequency factorisation (module docstring)
LU_OPTIONS = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.1,
              "options": {"SymmetricMode": True}}


class SparseTransfer:
    """Frequency evaluations of a stacked system ``(A, I⊗B̂, I⊗C)``.

    Parameters
    ----------
    A : sparse or array_like, shape (n, n)
    B_hat, C_hat : array_like
        One follower's input and output matrices.
    blocks : int
        Number of followers.

    Attributes
    ----------
    evaluations : int
        Calls of :meth:`sigma`.
    solves : int
        Sparse triangular solve pairs (one column each) over all calls.
    """

    def __init__(self, A, B_hat, C_hat, blocks):
        self.A = sp.csc_matrix(A, dtype=complex)
        self.B_hat = np.asarray(B_hat, dtype=float)
        self.C_hat = np.asarray(C_hat, dtype=float)
        self.blocks = int(blocks)
        self.n = self.A.shape[0]
        self.evaluations = 0
        self.solves = 0
        self._eye = sp.identity(self.n, dtype=complex, format="csc")
        self._v = None                      # last right singular vector (warm start)

    def _B(self, w):
        return (w.reshape(self.blocks, -1) @ self.B_hat.T).ravel()

    def _Bh(self, x):
        return (x.reshape(self.blocks, -1) @ self.B_hat).ravel()

    def _C(self, x):
        return (x.reshape(self.blocks, -1) @ self.C_hat.T).ravel()

    def _Ch(self, y):
        return (y.reshape(self.blocks, -1) @ self.C_hat).ravel()

    def factor(self, z):
        """SuperLU of ``zI - A`` (None when it is exactly singular)."""
        M = (z * self._eye - self.A).tocsc()
        try:
            return spla.splu(M, **LU_OPTIONS)
        except RuntimeError:                       # exactly singular
            return None

    def sigma(self, omega, exact=False):
        """σ_max(T(e^{jω})), a lower bound to rounding (inf when ``zI - A`` is singular).

        ``exact=True`` forms T densely whatever its width (σ_max to rounding,
        where the Lanczos route may stop at a smaller singular value)."""
        self.evaluations += 1
        with small_dense():                # one BLAS thread: small kernels, shared cores
            lu = self.factor(np.exp(1j * float(omega)))
            if lu is None:
                return float("inf")
            m_in = self.blocks * self.B_hat.shape[1]
            if exact or m_in <= DENSE_COLUMNS:
                return self._dense_sigma(lu, m_in)
            return self._lanczos_sigma(lu, m_in)

    def _dense_sigma(self, lu, m_in):
        Bd = np.kron(np.eye(self.blocks), self.B_hat).astype(complex)
        X = lu.solve(Bd)
        self.solves += m_in
        T = (X.reshape(self.blocks, -1, m_in).transpose(0, 2, 1)
             @ self.C_hat.T).transpose(0, 2, 1).reshape(-1, m_in)
        G = T.conj().T @ T
        if not np.all(np.isfinite(G)):             # beyond the float range: no bound
            raise np.linalg.LinAlgError("T(z)ᴴ T(z) overflows")
        return float(np.linalg.norm(T @ top_eigenvector(G)))

    def _lanczos_sigma(self, lu, m_in):
        """Largest singular value by Golub-Kahan-Lanczos, warm-started (module docstring)."""
        def matvec(w):
            self.solves += 1
            return self._C(lu.solve(self._B(w)))

        def rmatvec(y):
            self.solves += 1
            return self._Bh(lu.solve(self._Ch(y), trans="H"))

        v = self._v
        if v is None or v.size != m_in:
            v = np.random.default_rng(0).standard_normal(m_in).astype(complex)
        value = 0.0
        for _ in range(MAX_RESTARTS):
            value, v, converged = _bidiagonal_lanczos(matvec, rmatvec, v, KRYLOV_STEPS,
                                                      LANCZOS_TOL)
            if converged:
                break
        self._v = v
        return float(value)


def top_eigenvector(G):
    """A unit eigenvector of the largest eigenvalue of the Hermitian G.

    LAPACK's subset routine (``eigh(subset_by_index=...)``) returned no vector
    at all for the Gram matrix of a 300-car platoon's design, whose largest
    eigenvalue is repeated many times (tests/data/eigh_subset_failure.npz);
    the full decomposition is the fallback.
    """
    n = G.shape[0]
    _, vec = sla.eigh(G, subset_by_index=[n - 1, n - 1])
    if vec.shape[1] == 0:
        _, vecs = np.linalg.eigh(G)
        vec = vecs[:, -1:]
    return vec[:, 0]


def _bidiagonal_lanczos(matvec, rmatvec, v, steps, tol):
    """Golub-Kahan-Lanczos bidiagonalisation of T from `v`, full reorthogonalisation.

    ``T V_k = U_k B_k`` holds exactly (to rounding), so σ_max(B_k) = ‖T V_k q‖
    for its right singular vector q: a Ritz value, never above σ_max(T).

    Returns
    -------
    value : float
        σ_max(B_k).
    vector : ndarray
        The Ritz vector ``V_k q`` (unit norm): the next restart or warm start.
    converged : bool
        The residual ``‖T^H u - σ v‖`` is at most ``tol·σ``.
    """
    V = np.empty((v.size, steps), dtype=complex)
    U = []
    alpha, beta = [], []
    V[:, 0] = v / np.linalg.norm(v)
    u = matvec(V[:, 0])
    for k in range(steps):
        a = np.linalg.norm(u)
        if a == 0.0:
            return 0.0, V[:, 0], True
        U.append(u / a)
        alpha.append(a)
        w = rmatvec(U[-1]) - a * V[:, k]
        w -= V[:, :k + 1] @ (V[:, :k + 1].conj().T @ w)          # full reorthogonalisation
        b = np.linalg.norm(w)
        beta.append(b)
        Bk = np.diag(alpha) + np.diag(beta[:-1], 1)
        P, S, Qh = np.linalg.svd(Bk)
        if b * abs(P[-1, 0]) <= tol * S[0] or k == steps - 1 or b == 0.0:
            vec = V[:, :k + 1] @ Qh[0].conj()
            return float(S[0]), vec / np.linalg.norm(vec), bool(b * abs(P[-1, 0]) <= tol * S[0])
        V[:, k + 1] = w / b
        Um = np.array(U).T
        u = matvec(V[:, k + 1]) - b * U[-1]
        u -= Um @ (Um.conj().T @ u)
    raise AssertionError("unreachable")


def _grid():
    lin = np.linspace(0.0, np.pi, 25)
    log = np.geomspace(1e-5, np.pi, 30)
    return np.unique(np.concatenate([lin, log]))


def _nearby_poles(transfer, omega, k=POLE_COUNT):
    """The `k` poles of the network nearest ``e^{jω}`` (shift-invert Arnoldi, one LU).

    At most `POLE_RESTARTS` Arnoldi restarts (clustered, defective poles
    converge slowly); then only the poles that converged.  Candidates only: no
    result depends on their accuracy.
    """
    if transfer.n <= k + 2:
        return np.linalg.eigvals(transfer.A.toarray())
    z = np.exp(1j * float(omega))
    lu = transfer.factor(z)
    if lu is None:
        return np.array([z])
    op = spla.LinearOperator((transfer.n, transfer.n), dtype=complex,
                             matvec=lambda x: -lu.solve(np.asarray(x, complex).ravel()))
    try:
        return spla.eigs(transfer.A, k=k, sigma=z, OPinv=op, which="LM",
                         return_eigenvectors=False, tol=1e-6, maxiter=POLE_RESTARTS,
                         ncv=min(transfer.n - 1, 4 * k), v0=np.ones(transfer.n, dtype=complex))
    except spla.ArpackNoConvergence as exc:
        return np.asarray(exc.eigenvalues)
    except (RuntimeError, ValueError):
        return np.array([])


def _resonances(transfer, grid, vals):
    """Frequencies of lightly damped poles that the grid cannot resolve.

    Around the two largest local maxima of the grid, the nearest poles λ; a
    pole whose distance δ = 1 - |λ| to the unit circle is below the grid
    spacing at its angle θ gives the frequencies θ and θ ± 2δ (a sharp
    resonance peaks within about δ of θ).
    """
    inner = [k for k in range(len(grid))
             if vals[k] >= vals[max(k - 1, 0)] and vals[k] >= vals[min(k + 1, len(grid) - 1)]]
    out = []
    for k in sorted(inner, key=lambda k: -vals[k])[:2]:
        for lam in _nearby_poles(transfer, grid[k]):
            theta, delta = abs(float(np.angle(lam))), 1.0 - abs(lam)
            if not 0.0 < delta < 0.5:
                continue
            j = int(np.searchsorted(grid, theta))
            spacing = grid[min(j, len(grid) - 1)] - grid[max(j - 1, 0)]
            if delta < spacing:
                out += [theta, theta - 2 * delta, theta + 2 * delta]
    return np.clip(np.asarray(out, dtype=float), 0.0, np.pi)


def sigma_or_nan(transfer, w, exact=False):
    """σ_max at ω, or NaN when the evaluation breaks down in floating point (an
    SVD that does not converge near the float range: no bound is claimed)."""
    try:
        return transfer.sigma(w, exact)
    except (np.linalg.LinAlgError, ArithmeticError, ValueError):
        return float("nan")


def peak_search(transfer, rtol=1e-6, extra=()):
    """The largest σ_max found over ω in [0, π]: a grid, resonances, local refinements.

    The grid (25 linear and 30 logarithmic points, plus `extra`) is completed by
    the angles of lightly damped poles near its largest values
    (:func:`_resonances`: peaks narrower than the grid spacing), then the four
    largest local maxima are refined by a bounded scalar search.

    Returns ``(value, omega)``; `value` is a lower bound of the H∞ norm (every
    value is an evaluation at a real frequency; evaluations that break down in
    floating point are skipped, and NaN is returned when all of them do).
    """
    from scipy.optimize import minimize_scalar

    grid = np.unique(np.concatenate([_grid(), np.asarray(extra, float).ravel()]))
    vals = np.array([sigma_or_nan(transfer, w) for w in grid])
    if np.all(np.isnan(vals)):
        return float("nan"), float("nan")
    best = int(np.nanargmax(vals))
    if not np.isfinite(vals[best]):
        return float("inf"), float(grid[best])
    with small_dense():
        more = np.setdiff1d(np.unique(_resonances(transfer, grid, vals)), grid)
    if more.size:
        grid = np.concatenate([grid, more])
        vals = np.concatenate([vals, [sigma_or_nan(transfer, w) for w in more]])
        order = np.argsort(grid)
        grid, vals = grid[order], vals[order]
        best = int(np.nanargmax(vals))
        if not np.isfinite(vals[best]):
            return float("inf"), float(grid[best])
    interior = [k for k in range(len(grid))
                if vals[k] >= vals[max(k - 1, 0)] and vals[k] >= vals[min(k + 1, len(grid) - 1)]]
    interior = sorted(interior, key=lambda k: -vals[k])[:4]
    top_val, top_w = float(vals[best]), float(grid[best])
    for k in interior:
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        if hi <= lo:
            continue
        res = minimize_scalar(lambda w: -np.nan_to_num(sigma_or_nan(transfer, w), nan=0.0),
                              bounds=(lo, hi), method="bounded",
                              options={"xatol": max(1e-12, 1e-4 * np.sqrt(rtol) * hi)})
        if -res.fun > top_val:
            top_val, top_w = float(-res.fun), float(res.x)
    return top_val, top_w
