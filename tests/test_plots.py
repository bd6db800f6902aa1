"""The plot helpers draw what they say: line counts, Nyquist limits, γ line."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import hinf_tracking as ht  # noqa: E402
from hinf_tracking import plots  # noqa: E402

from conftest import leader_problem  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture
def sim(paper, paper_F):
    return ht.simulate(paper, paper_F, 300, [1.0, 0.5, -0.5],
                       disturbance=ht.paper_disturbance(paper, 300))


def test_states_figures(sim):
    for block in (1, 2, 3):
        fig = plots.plot_states(sim, block)
        ax = fig.axes[0]
        assert len(ax.lines) == 1 + 4                     # leader + 4 followers
        np.testing.assert_allclose(ax.lines[0].get_ydata(), sim.theta[:, block - 1])
        assert "samples" in ax.get_xlabel() and ax.get_ylabel()
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("follower 5" in s for s in labels)
    assert "x_5" in "".join(t.get_text() for t in fig.axes[0].get_legend().get_texts())


def test_tracking_and_energy(sim):
    fig = plots.plot_tracking_error(sim)
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), sim.tracking_error)
    fig = plots.plot_energy(sim, 0.5)
    ax = fig.axes[0]
    assert len(ax.lines) == 2
    np.testing.assert_allclose(ax.lines[1].get_ydata(), 0.25 * sim.energy_w)


def test_mode_sigmas_lines_nyquist_and_gamma(paper, paper_F):
    fig = plots.plot_mode_sigmas(paper, paper_F, gamma=0.5)
    ax = fig.axes[0]
    solid = [ln for ln in ax.lines if not ln.get_label().startswith("_")]
    # 4 modes + network + γ line
    assert len(solid) == 6
    assert ax.get_xlim()[1] == pytest.approx(np.pi)
    gamma_line = solid[-1]
    np.testing.assert_allclose(gamma_line.get_ydata(), [0.5, 0.5])
    # the network curve is the pointwise max of the modes (Theorem 1)
    modes = np.array([ln.get_ydata() for ln in solid[:4]])
    np.testing.assert_allclose(solid[4].get_ydata(), modes.max(axis=0), rtol=1e-8)
    # peaks marked at the exact norms
    peaks = sorted(ln.get_ydata()[0] for ln in ax.lines if ln.get_label() == "_peak")
    np.testing.assert_allclose(peaks, sorted(ht.mode_norms(paper, paper_F)[0]), rtol=1e-9)
    assert r"lambda$=" in solid[0].get_label()


def test_mode_sigmas_dt_nyquist(paper_F):
    A = np.array(ht.PAPER_ADJACENCY)
    prob = leader_problem(A, dt=0.1)
    fig = plots.plot_mode_sigmas(prob, paper_F, network="modes")
    assert fig.axes[0].get_xlim()[1] == pytest.approx(np.pi / 0.1)
    assert "rad/s" in fig.axes[0].get_xlabel()


def test_mode_bode(paper, paper_F):
    cplt = plots.plot_mode_bode(paper, paper_F, indices=[0, 3])
    mag_ax = np.ravel(cplt.axes)[0]
    assert mag_ax.get_xlim()[1] == pytest.approx(np.pi)
    assert len([ln for ln in mag_ax.lines if not ln.get_label().startswith("_")]) >= 2


def test_norm_vs_lambda(paper, paper_F):
    fig = plots.plot_norm_vs_lambda(paper, paper_F, num=101)
    ax = fig.axes[0]
    curve, marks = ax.lines[0], ax.lines[1]
    assert len(curve.get_xdata()) == 101
    np.testing.assert_allclose(marks.get_xdata(), paper.eigenvalues)
    np.testing.assert_allclose(marks.get_ydata(), ht.mode_norms(paper, paper_F)[0])
    assert ax.get_xlim() == (-1, 1)
    # the curve at λ_i matches the marked norms
    interp = np.interp(paper.eigenvalues, curve.get_xdata(), curve.get_ydata())
    np.testing.assert_allclose(interp, marks.get_ydata(), rtol=2e-2)
