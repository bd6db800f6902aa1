"""Figures: the paper's Figs. 2-6, and frequency-domain views of the modes.

Every function returns the matplotlib ``Figure`` it drew (``plot_mode_bode``
returns python-control's ``ControlPlot``, whose ``.figure`` is the Figure),
and never calls ``plt.show()``.  matplotlib is imported at call time.

Discrete-time frequency axes run in rad per time unit (rad/sample for
``dt=True``) and stop at the Nyquist frequency π/dt.

Energy plot (the paper's Fig. 6): the paper's caption plots ``Σ eᵀe`` against
``γ Σ ωᵀω``, mixing γ and γ².  Definition 1 (‖T_ωe‖∞ < γ) bounds energies as
``Σ‖e‖² <= γ² Σ‖ω‖²``, so the curve drawn here is ``γ² Σ‖ω‖²``.
"""

import numpy as np

from ._validation import as_dt_value, as_gain, as_positive_float
from .exceptions import DimensionError
from .modes import decoupled_modes, mode_norms, norm_vs_lambda

__all__ = ["plot_states", "plot_tracking_error", "plot_energy", "plot_mode_sigmas",
           "plot_mode_bode", "plot_norm_vs_lambda", "nyquist_frequency"]


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _finish(ax, xlabel, ylabel, title, legend_size=None):
    """Labels, title, legend and grid: the same finish on every figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=legend_size)
    ax.grid(True, which="both", alpha=0.3)
    return ax.figure


def _time_label(dt):
    return "time step k (samples)" if dt is True else "time t (s)"


def nyquist_frequency(dt):
    """π/dt (π rad/sample for ``dt=True``)."""
    return np.pi / as_dt_value(dt)


def _freq_unit(dt):
    return "rad/sample" if dt is True else "rad/s"


def plot_states(sim, block, component=0, ax=None):
    """The paper's Figs. 2-4: one leader state block against the followers'.

    Parameters
    ----------
    sim : Simulation
        A full simulation (``store="full"``).
    block : int
        1-based block s of Θ = (θ_1, ..., θ_n).  For s < n the followers'
        estimates z_i^s are drawn (Figs. 2-3); for s = n their states x_i
        (Fig. 4).
    component : int, optional
        Which entry of the m0-vector block.
    """
    if sim.theta is None:
        raise DimensionError("plot_states needs a full simulation (store='full')")
    nf, m0 = sim.x.shape[1], sim.x.shape[2]
    n = sim.theta.shape[1] // m0
    if not 1 <= block <= n or not 0 <= component < m0:
        raise DimensionError(f"block must be in 1..{n} and component in 0..{m0 - 1}; "
                             f"got block={block}, component={component}")
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 4))
    t = sim.time
    idx = (block - 1) * m0 + component
    ax.plot(t, sim.theta[:, idx], "k-", lw=2.2, label=rf"leader $\theta_{{{block}}}$")
    follower = sim.zeta[:, :, idx]
    sym = rf"z_i^{{{block}}}" if block < n else "x_i"
    for i in range(nf):
        ax.plot(t, follower[:, i], "--", lw=1.2,
                label=rf"follower {i + 2}: ${sym.replace('i', str(i + 2))}$")
    what = "estimates" if block < n else "states"
    _finish(ax, _time_label(sim.dt), "state value (units of the leader's state)",
            rf"Leader state $\theta_{{{block}}}$ and the followers' {what}", 8)
    ax.legend(fontsize=8, ncol=2)
    return fig


def plot_tracking_error(sim, ax=None, log=True):
    """The paper's Fig. 5: E(k) = Σ_i ‖ζ_i(k) - Θ(k)‖²."""
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 4))
    data = sim.tracking_error
    (ax.semilogy if log else ax.plot)(sim.time, np.maximum(data, 1e-300) if log else data,
                                      "b-", label=r"$E(k)=\sum_i\|\zeta_i(k)-\Theta(k)\|^2$")
    return _finish(ax, _time_label(sim.dt), "squared tracking error (state units²)",
                   "Consensus tracking error")


def plot_energy(sim, gamma, ax=None):
    """The paper's Fig. 6 with γ² (see module docstring).

    Draws ``Σ_{t<=T} ‖e(t)‖²`` and ``γ² Σ_{t<T} ‖ω(t)‖²`` against the horizon T.
    """
    gamma = as_positive_float(gamma, "gamma")
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 4))
    ax.plot(sim.time, sim.energy_e, "b-", label=r"$\sum_{k\leq T}\|e(k)\|^2$")
    ax.plot(sim.time, gamma**2 * sim.energy_w, "r--",
            label=rf"$\gamma^2\sum_{{k<T}}\|\omega(k)\|^2$, $\gamma$={gamma:.4g}")
    return _finish(ax, "horizon " + _time_label(sim.dt), "energy (squared signal units)",
                   "Energy of the performance output against the disturbance")


def _omega_grid(dt, num=600, wmin=1e-3):
    wmax = nyquist_frequency(dt) * (1 - 1e-12)   # stay just below Nyquist
    return np.logspace(np.log10(wmin * wmax), np.log10(wmax), num)


def _sigma_max(ct, sys, omega):
    mag = np.asarray(ct.singular_values_response(sys, omega).magnitude)
    return mag.reshape(-1, len(omega))[0]


def plot_mode_sigmas(problem, F, gamma=None, omega=None, network="auto", ax=None):
    """Largest singular value of every decoupled mode, the network's, and γ.

    Parameters
    ----------
    problem : TrackingProblem
    F : array_like
    gamma : float, optional
        Draw the horizontal line σ = γ.
    omega : array_like, optional
        Frequencies (rad per time unit); default: 600 log-spaced points up to
        Nyquist.
    network : {"auto", "direct", "modes", None}
        How the network's σ_max(ω) is drawn: "direct" from the stacked system
        (``control.singular_values_response``), "modes" as the pointwise
        maximum over the modes (equal for undirected graphs, Theorem 1),
        "auto": direct up to 300 network states, otherwise modes; None: not drawn.

    Returns
    -------
    matplotlib.figure.Figure
        Lines in order: one per mode, then the network (if drawn), then γ
        (if given).  Each mode's peak is marked with a dot (a separate
        ``Line2D`` with a single point, labelled with ``_``).

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import hinf_tracking as ht
    >>> from hinf_tracking import plots
    >>> fig = plots.plot_mode_sigmas(ht.paper_example(), ht.PAPER_PRINTED["F"], gamma=0.5)
    >>> round(float(fig.axes[0].get_xlim()[1]), 6)   # stops at Nyquist, π rad/sample
    3.141593
    """
    import control as ct

    from .network import NetworkClosedLoop

    F = as_gain(F, problem)
    omega = _omega_grid(problem.dt) if omega is None else np.asarray(omega, float)
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(8, 4.5))
    modes = decoupled_modes(problem, F)
    norms, fpeaks = mode_norms(problem, F)
    sig_modes = []
    for lam, sys in zip(problem.eigenvalues, modes):
        sv = _sigma_max(ct, sys, omega)
        sig_modes.append(sv)
        ax.loglog(omega, sv, lw=1.2, label=rf"mode $\lambda$={np.real(lam):+.4f}")
    for nrm, fp in zip(norms, fpeaks):
        if np.isfinite(nrm) and np.isfinite(fp) and fp > 0:
            ax.plot([fp], [nrm], "o", ms=5, color="k", label="_peak")
    if network == "auto":
        network = "direct" if problem.n_followers * problem.order <= 300 else "modes"
    if network == "direct":
        net = NetworkClosedLoop(problem, F).system
        sv = _sigma_max(ct, net, omega)
        ax.loglog(omega, sv, "k:", lw=3, label=r"network $\sigma_{max}$ (direct)")
    elif network == "modes":
        ax.loglog(omega, np.max(sig_modes, axis=0), "k:", lw=3,
                  label=r"network $\sigma_{max}$ (max over modes)")
    if gamma is not None:
        gamma = as_positive_float(gamma, "gamma")
        ax.axhline(gamma, color="r", ls="--", lw=1.5, label=rf"$\gamma$ = {gamma:.4g}")
    ax.set_xlim(omega[0], nyquist_frequency(problem.dt))
    return _finish(ax, f"frequency ω ({_freq_unit(problem.dt)}); Nyquist = π/dt",
                   r"largest singular value $\sigma_{max}$ (gain)",
                   "Decoupled modes against the network", 8)


def plot_mode_bode(problem, F, indices=None, omega=None):
    """Bode plots of chosen decoupled modes (python-control's ``bode_plot``).

    Parameters
    ----------
    indices : sequence of int, optional
        Mode indices in the order of ``problem.eigenvalues``; default: the
        modes with the smallest and the largest λ.
    omega : array_like, optional

    Returns
    -------
    control.ControlPlot
        ``.figure`` is the matplotlib Figure; the frequency axis stops at
        the Nyquist frequency.
    """
    import control as ct

    F = as_gain(F, problem)
    modes = decoupled_modes(problem, F)
    if indices is None:
        indices = sorted({0, len(modes) - 1})
    indices = list(indices)
    for i in indices:
        if not 0 <= i < len(modes):
            raise DimensionError(f"indices must be in 0..{len(modes) - 1}, got {i}")
    omega = _omega_grid(problem.dt) if omega is None else np.asarray(omega, float)
    # python-control 0.10.2 mis-indexes explicit labels for non-square MIMO
    # systems, so name the systems and relabel the lines afterwards.
    chosen, pretty = [], {}
    for i in indices:
        sys = modes[i]
        name = f"mode{i}"
        chosen.append(ct.ss(sys.A, sys.B, sys.C, sys.D, sys.dt, name=name))
        pretty[name] = f"mode {i} (λ={np.real(problem.eigenvalues[i]):+.4f})"
    responses = [ct.frequency_response(sys, omega) for sys in chosen]
    cplt = ct.bode_plot(responses, plot_phase=True)
    for ax in np.ravel(cplt.axes):
        for line in ax.lines:
            label = line.get_label()
            for name, nice in pretty.items():
                if label == name or label.endswith(", " + name) or label.endswith(" " + name):
                    line.set_label(label[: len(label) - len(name)] + nice)
        if ax.get_legend() is not None:
            ax.legend(fontsize=7)
    for ax in np.ravel(cplt.axes):
        ax.set_xlim(omega[0], nyquist_frequency(problem.dt))
    return cplt


def plot_norm_vs_lambda(problem, F, num=801, ax=None):
    """‖Â - (1-λ)FC̃‖∞ as a function of λ over (-1, 1), the λ_i marked.

    Shows which eigenvalue is the worst and why Theorem 2 (which uses only
    λ0 = max|λ_i|) covers every mode: the LMI holds on the whole interval
    [-λ0, λ0].

    Returns
    -------
    matplotlib.figure.Figure
        Lines: the curve, then the markers of the actual λ_i, then the
        ±λ0 lines.
    """
    F = as_gain(F, problem)
    lam = np.linspace(-1, 1, num + 2)[1:-1]
    curve = norm_vs_lambda(problem, F, lam)
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 4))
    ax.semilogy(lam, np.where(np.isfinite(curve), curve, np.nan), "b-",
                label=r"$\|\hat A-(1-\lambda)F\tilde C\|_\infty$")
    ev = np.real(problem.eigenvalues)
    vals, _ = mode_norms(problem, F)
    ax.semilogy(ev, np.where(np.isfinite(vals), vals, np.nan), "ro", ms=6,
                label=r"graph's $\lambda_i$")
    lam0 = problem.lambda0
    ax.axvline(lam0, color="gray", ls="--", label=rf"$\pm\lambda_0$ = ±{lam0:.4f}")
    ax.axvline(-lam0, color="gray", ls="--")
    finite = curve[np.isfinite(curve)]
    if finite.size == 0:
        ax.text(0.5, 0.5, "unstable for every λ", transform=ax.transAxes, ha="center")
    ax.set_xlim(-1, 1)
    return _finish(ax, r"eigenvalue $\lambda$ of $\breve D$ (dimensionless)",
                   r"H$_\infty$ norm of the mode (gain)",
                   "Mode norm as a function of λ (gaps: unstable)", 8)
