"""Agent-level simulation of the protocol, as each follower runs it.

Each follower i holds its own state x_i (3), its estimator states
z_i^1..z_i^{n-1} (9) and its local controller (8); it hears only its
neighbours' outputs y_j = E x_j and, when pinned, the leader's output
ŷ_i = c_i E θ_n.  Nothing here integrates the closed-loop formula (10): the
agents' own equations are stepped, vectorised over agents (one sparse or dense
product with the follower adjacency per step), and the tests check that they
reproduce the network error dynamics of :class:`NetworkClosedLoop`.

Time indexing: ``theta[k]``, ``x[k]``... hold the states at step k
(k = 0..steps) and ``w[k]`` is ω(k), the disturbance that enters x(k+1).
Energies: ``energy_e[k] = Σ_{t<=k} ‖e(t)‖²`` and ``energy_w[k] = Σ_{t<k} ‖ω(t)‖²``.
Because e(t) depends on ω only up to t-1, from a zero initial error
``energy_e[T] <= γ² energy_w[T]`` at every horizon T whenever ``‖T_ωe‖∞ <= γ``.
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ._validation import as_choice, as_gain, as_matrix, as_nonneg_int
from .exceptions import DimensionError, InputTypeError, NonFiniteError

__all__ = ["simulate", "Simulation", "paper_disturbance"]


@dataclass
class Simulation:
    """Trajectories of an agent-level simulation (time is the first axis).

    With ``store="summary"`` only ``tracking_error``, ``energy_e`` and
    ``energy_w`` are kept; the other arrays are None.

    Attributes
    ----------
    theta : (steps+1, n*m0)
    x : (steps+1, N-1, m0)
    z : (steps+1, N-1, n-1, m0)
    zeta : (steps+1, N-1, n*m0)
        ``(z_i^1, ..., z_i^{n-1}, x_i)``, eq. (closed-loop-state).  ``x`` and
        ``z`` are views into it (the trajectories are stored once).
    rho : (steps+1, N-1, n*m0)
        ``zeta - theta``.
    e : (steps+1, N-1, p)
        ``C ρ_i``.
    w : (steps, N-1, m_w)
    tracking_error : (steps+1,)
        ``E(k) = Σ_i ‖ζ_i(k) - Θ(k)‖²``.
    energy_e, energy_w : (steps+1,)
        Running sums of ‖e‖² and ‖ω‖² (see the module docstring).
    dt : True or float
    """

    theta: np.ndarray
    x: np.ndarray
    z: np.ndarray
    zeta: np.ndarray
    rho: np.ndarray
    e: np.ndarray
    w: np.ndarray
    tracking_error: np.ndarray
    energy_e: np.ndarray
    energy_w: np.ndarray
    dt: object = True

    @property
    def steps(self):
        return self.tracking_error.shape[0] - 1

    def __repr__(self):
        kind = "full" if self.x is not None else "summary"
        nf = "?" if self.x is None else self.x.shape[1]
        return (f"Simulation({kind}, steps={self.steps}, followers={nf}, "
                f"E(0)={self.tracking_error[0]:.4g}, E(end)={self.tracking_error[-1]:.4g}, "
                f"energy_e={self.energy_e[-1]:.4g}, energy_w={self.energy_w[-1]:.4g})")

    @property
    def time(self):
        """Sample times: k for ``dt=True``, k*dt otherwise."""
        k = np.arange(self.steps + 1)
        return k if self.dt is True else k * self.dt


def paper_disturbance(problem, steps):
    """The disturbance of Section IV: ω_i(k) = 25 sin(i(k-1)) w̄(k).

    ``i`` is the paper's follower label (2..N, i.e. node index + 1) and
    ``w̄(k) = 1`` for ``0 <= k <= 200``, 0 afterwards.  Every disturbance
    channel gets the same signal when ``m_w > 1``.

    Returns
    -------
    ndarray, shape (steps, N-1, m_w)

    Examples
    --------
    >>> import hinf_tracking as ht
    >>> w = ht.paper_disturbance(ht.paper_example(), 300)
    >>> w.shape, bool((w[201:] == 0).all())
    ((300, 4, 1), True)
    """
    steps = as_nonneg_int(steps, "steps")
    k = np.arange(steps)[:, None]
    labels = np.arange(2, problem.N + 1)[None, :]
    wbar = (k <= 200).astype(float)
    w = 25.0 * np.sin(labels * (k - 1)) * wbar
    return np.repeat(w[:, :, None], problem.m_w, axis=2)


def _disturbance(problem, disturbance, steps):
    shape = (steps, problem.n_followers, problem.m_w)
    if disturbance is None:
        return lambda k: None
    if callable(disturbance):
        def get(k):
            wk = np.asarray(disturbance(k), dtype=float)
            if wk.shape != shape[1:]:
                raise DimensionError(
                    f"disturbance(k) must return shape {shape[1:]}, got {wk.shape} at k={k}")
            if not np.all(np.isfinite(wk)):
                raise NonFiniteError(f"disturbance(k) must be finite, got NaN/inf at k={k}")
            return wk
        return get
    try:
        arr = np.asarray(disturbance, dtype=float)
    except (TypeError, ValueError):
        raise InputTypeError("disturbance must be None, an array of shape "
                             f"{shape} or a callable k -> {shape[1:]}; got "
                             f"{type(disturbance).__name__}") from None
    if arr.shape != shape:
        raise DimensionError(f"disturbance must have shape (steps, N-1, m_w) = {shape}, "
                             f"got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError("disturbance must be finite, got NaN or inf")
    return lambda k: arr[k]


def _initial(value, name, shape):
    if value is None:
        return np.zeros(shape)
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        if arr.size == int(np.prod(shape)):
            arr = arr.reshape(shape)
        else:
            raise DimensionError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name} must be finite, got NaN or inf")
    return arr


def simulate(problem, F, steps, theta0, x0=None, z0=None, disturbance=None,
             store="full"):
    """Run the leader and every follower's protocol for `steps` steps.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like, shape (n*m0, m_y)
    steps : int
    theta0 : array_like, shape (n*m0,)
        The leader's initial state Θ(0) (unknown to the followers).
    x0 : array_like, shape (N-1, m0), optional
        Followers' initial states; zeros by default.
    z0 : array_like, shape (N-1, n-1, m0), optional
        Estimators' initial states; zeros by default.
    disturbance : None, array_like (steps, N-1, m_w), or callable
        ``w[k]`` (or ``disturbance(k)``) is ω(k), entering x(k+1).
    store : {"full", "summary"}
        "summary" keeps only E(k) and the energies, for runs whose full
        trajectories would not fit in memory.

    Returns
    -------
    Simulation

    Examples
    --------
    >>> import numpy as np, hinf_tracking as ht
    >>> prob = ht.paper_example()
    >>> sim = ht.simulate(prob, ht.PAPER_PRINTED["F"], 2000, theta0=[1.0, 0.0, 0.0])
    >>> bool(sim.tracking_error[-1] < 1e-6 * sim.tracking_error[0])
    True
    """
    F = as_gain(F, problem)
    steps = as_nonneg_int(steps, "steps")
    as_choice(store, "store", ("full", "summary"))
    full = store == "full"
    n, m0, nf = problem.n, problem.m0, problem.n_followers
    order = problem.order
    theta = as_matrix(theta0, "theta0", shape=(order, 1)).ravel()
    x = _initial(x0, "x0", (nf, m0))
    z = _initial(z0, "z0", (nf, n - 1, m0)).reshape(nf, (n - 1) * m0)
    get_w = _disturbance(problem, disturbance, steps)

    # local controller (8) and estimator (9) blocks
    Ah = problem.leader_A
    k_z = (n - 1) * m0
    A_zz, A_zx = Ah[:k_z, :k_z], Ah[:k_z, k_z:]
    A_nz, A_check = Ah[k_z:, :k_z], Ah[k_z:, k_z:] - problem.follower_A
    F_z, F_n = F[:k_z], F[k_z:]
    E, C, Bw, Af = problem.E, problem.C, problem.B_w, problem.follower_A
    # relative information (6): neighbours' outputs and the pinned leader output
    adj = problem.adjacency
    neigh = adj[1:, 1:]
    neigh = neigh.tocsr() if sp.issparse(neigh) else np.asarray(neigh)
    c = problem.pinning
    kappa = problem.kappa
    own = (np.asarray(neigh.sum(axis=1)).ravel() + c)[:, None]   # Σ_j a_ij + c_i

    # x and z are returned as views into zeta = (z, x): stored once
    shapes = {"theta": (steps + 1, order), "zeta": (steps + 1, nf, order),
              "e": (steps + 1, nf, problem.p)}
    out = {k: np.empty(s) for k, s in shapes.items()} if full else {}
    track = np.empty(steps + 1)
    e_energy = np.empty(steps + 1)
    w_energy = np.zeros(steps + 1)
    acc_e = acc_w = 0.0
    w_store = np.empty((steps, nf, problem.m_w)) if full else None
    for k in range(steps + 1):
        zeta = np.concatenate([z, x], axis=1)          # eq. (closed-loop-state)
        rho = zeta - theta[None, :]
        ek = rho @ C.T
        track[k] = float(np.sum(rho * rho))
        acc_e += float(np.sum(ek * ek))
        e_energy[k] = acc_e
        if full:
            out["theta"][k] = theta
            out["zeta"][k] = zeta
            out["e"][k] = ek
        if k == steps:
            break
        wk = get_w(k)
        # what each follower measures and hears
        y = x @ E.T                                     # own output, sent to neighbours
        y_hat = np.outer(c, E @ theta[k_z:])            # leader's output, pinned only
        eps = (own * y - neigh @ y - y_hat) / kappa
        u = x @ A_check.T + z @ A_nz.T - eps @ F_n.T    # local controller (8)
        z_next = x @ A_zx.T + z @ A_zz.T - eps @ F_z.T  # estimator (9)
        x_next = x @ Af.T + u                           # follower (3)
        if wk is not None:
            x_next = x_next + wk @ Bw.T
            acc_w += float(np.sum(wk * wk))
            if full:
                w_store[k] = wk
        elif full:
            w_store[k] = 0.0
        w_energy[k + 1] = acc_w
        theta = Ah @ theta                              # leader (1)
        x, z = x_next, z_next
    if full:
        zeta_all = out["zeta"]
        rho_all = zeta_all - out["theta"][:, None, :]
        x_all = zeta_all[:, :, k_z:]
        z_all = zeta_all[:, :, :k_z].reshape(steps + 1, nf, n - 1, m0)
        return Simulation(out["theta"], x_all, z_all, zeta_all, rho_all,
                          out["e"], w_store, track, e_energy, w_energy, problem.dt)
    return Simulation(None, None, None, None, None, None, None, track, e_energy,
                      w_energy, problem.dt)
