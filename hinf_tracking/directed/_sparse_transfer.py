"""σ_max of the stacked network's transfer matrix at one frequency, by sparse LU.

``T(z) = (I ⊗ C) (zI - A)⁻¹ (I ⊗ B̂ω)`` with A the sparse network matrix of
eq. (13).  One complex sparse LU of ``zI - A`` per frequency; the largest
singular value from the dense ``T(z)`` when it has few columns, from ARPACK
(``svds`` on a LinearOperator: two triangular solves per product) otherwise.
The ARPACK value is a Ritz value, so it never exceeds the true σ_max beyond
rounding: every evaluation is a valid lower bound of the H∞ norm.
"""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

#: largest number of transfer-matrix columns for which T(z) is formed densely
DENSE_COLUMNS = 800


class SparseTransfer:
    """Frequency evaluations of a stacked system ``(A, I⊗B̂, I⊗C)``."""

    def __init__(self, A, B_hat, C_hat, blocks):
        self.A = sp.csc_matrix(A, dtype=complex)
        self.B_hat = np.asarray(B_hat, dtype=float)
        self.C_hat = np.asarray(C_hat, dtype=float)
        self.blocks = int(blocks)
        self.n = self.A.shape[0]
        self.evaluations = 0

    def _B(self, w):
        return (w.reshape(self.blocks, -1) @ self.B_hat.T).ravel()

    def _Bh(self, x):
        return (x.reshape(self.blocks, -1) @ self.B_hat).ravel()

    def _C(self, x):
        return (x.reshape(self.blocks, -1) @ self.C_hat.T).ravel()

    def _Ch(self, y):
        return (y.reshape(self.blocks, -1) @ self.C_hat).ravel()

    def sigma(self, omega):
        """σ_max(T(e^{jω})) (inf when ``zI - A`` is singular)."""
        self.evaluations += 1
        z = np.exp(1j * float(omega))
        M = (z * sp.identity(self.n, dtype=complex, format="csc") - self.A).tocsc()
        try:
            lu = spla.splu(M)
        except RuntimeError:                       # exactly singular
            return float("inf")
        m_in = self.blocks * self.B_hat.shape[1]
        if m_in <= DENSE_COLUMNS:
            Bd = np.kron(np.eye(self.blocks), self.B_hat).astype(complex)
            X = lu.solve(Bd)
            T = (X.reshape(self.blocks, -1, m_in).transpose(0, 2, 1)
                 @ self.C_hat.T).transpose(0, 2, 1).reshape(-1, m_in)
            return float(np.linalg.norm(T, 2))
        p_out = self.blocks * self.C_hat.shape[0]
        op = spla.LinearOperator(
            (p_out, m_in), dtype=complex,
            matvec=lambda w: self._C(lu.solve(self._B(np.asarray(w, complex).ravel()))),
            rmatvec=lambda y: self._Bh(lu.solve(self._Ch(np.asarray(y, complex).ravel()),
                                                trans="H")))
        s = spla.svds(op, k=1, tol=1e-12, return_singular_vectors=False,
                      random_state=np.random.default_rng(0))
        return float(np.max(s))


def _grid():
    lin = np.linspace(0.0, np.pi, 25)
    log = np.geomspace(1e-5, np.pi, 30)
    return np.unique(np.concatenate([lin, log]))


def peak_search(transfer, rtol=1e-6, extra=()):
    """The largest σ_max found over ω in [0, π]: a grid, then local refinements.

    Returns ``(value, omega)``; `value` is a lower bound of the H∞ norm (every
    value is an evaluation at a real frequency).
    """
    from scipy.optimize import minimize_scalar

    grid = np.unique(np.concatenate([_grid(), np.asarray(extra, float).ravel()]))
    vals = np.array([transfer.sigma(w) for w in grid])
    best = int(np.argmax(vals))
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
        res = minimize_scalar(lambda w: -transfer.sigma(w), bounds=(lo, hi), method="bounded",
                              options={"xatol": max(1e-12, 1e-4 * np.sqrt(rtol) * hi)})
        if -res.fun > top_val:
            top_val, top_w = float(-res.fun), float(res.x)
    return top_val, top_w
