"""Every public entry point refuses every kind of bad argument with our own error.

One table: (call, expected exception, message fragment).  Each row passes one
bad argument (everything else valid) and expects the exception class of
:mod:`hinf_tracking.exceptions` for that kind of mistake and a message that
names the argument.  Rows for modules whose checks are still missing are
marked ``xfail(strict=True)``: they fail today, and turn the suite red the
day the check is added without the mark being removed.
"""

import re

import control as ct
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import scipy.sparse as sp  # noqa: E402

import hinf_tracking as ht  # noqa: E402
from hinf_tracking import _validation as v  # noqa: E402
from hinf_tracking import certificates, cli, plots, spec, topology  # noqa: E402
from hinf_tracking.exceptions import (DimensionError, GraphError, HinfTrackingError,  # noqa: E402
                                      InputTypeError, NonFiniteError, ParameterError,
                                      SpecError, TheoremNotApplicableError)
from hinf_tracking.family import ModeFamily, unique_eigenvalues  # noqa: E402

PROB = ht.paper_example()
F = np.array(ht.PAPER_PRINTED["F"])
_CHAIN = np.zeros((3, 3))
_CHAIN[1, 0] = _CHAIN[2, 1] = 1.0                  # leader -> 1 -> 2, one-way
DIRECTED = ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], _CHAIN, [[1.0]],
                              0.15 * np.eye(3), h=0.2, require_undirected=False)
SIM = ht.simulate(PROB, F, 5, np.ones(3))
SUMMARY = ht.simulate(PROB, F, 5, np.ones(3), store="summary")
FAM = ModeFamily(PROB, F)
NET = ht.NetworkClosedLoop(PROB, F)
ADJ = np.array(ht.PAPER_ADJACENCY, dtype=float)
DB = PROB.D_breve
SYS = ct.ss(0.5, 1, 1, 0, True)
NAN_F = np.array([[0.0], [np.nan], [1.0]])
P3 = np.eye(3)
V3 = np.ones((3, 1))


def _fig_axes():
    return plt.subplots()[1]


ROWS = [
    # -- modes -----------------------------------------------------------------------
    ("mode_matrix problem=None", lambda: ht.mode_matrix(None, F, 0.5), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem, got NoneType"),
    ("mode_matrix F shape", lambda: ht.mode_matrix(PROB, np.ones((2, 2)), 0.5),
     DimensionError, "F must have shape (3, 1), got (2, 2)"),
    ("mode_matrix F nan", lambda: ht.mode_matrix(PROB, NAN_F, 0.5), NonFiniteError,
     "F must be finite"),
    ("mode_matrix F str", lambda: ht.mode_matrix(PROB, "F", 0.5), InputTypeError,
     "F must be a real numeric array, got str"),
    ("mode_matrix lam str", lambda: ht.mode_matrix(PROB, F, "0.5"), InputTypeError,
     "lam must be a real or complex number, got str"),
    ("mode_matrix lam inf", lambda: ht.mode_matrix(PROB, F, np.inf), NonFiniteError,
     "lam must be finite"),
    ("mode_matrix lam array", lambda: ht.mode_matrix(PROB, F, [0.5, 0.2]), InputTypeError,
     "lam must be a real or complex number, got list"),
    ("decoupled_modes problem=dict", lambda: ht.decoupled_modes({}, F), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem, got dict"),
    ("decoupled_modes F complex", lambda: ht.decoupled_modes(PROB, F * 1j), InputTypeError,
     "F must be real, got complex entries"),
    ("mode_norms problem=None", lambda: ht.mode_norms(None, F), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem"),
    ("mode_norms F ragged", lambda: ht.mode_norms(PROB, [[1.0], [2.0, 3.0]]), InputTypeError,
     "F must be a real numeric array"),
    ("mode_norms tol=1", lambda: ht.mode_norms(PROB, F, tol=1.0), ParameterError,
     "tol must be a number in [0, 1)"),
    ("mode_norms tol=-1e-3", lambda: ht.mode_norms(PROB, F, tol=-1e-3), ParameterError,
     "tol must be a number in [0, 1)"),
    ("mode_norms tol=nan", lambda: ht.mode_norms(PROB, F, tol=np.nan), ParameterError,
     "tol must be a number in [0, 1)"),
    ("mode_norms tol=str", lambda: ht.mode_norms(PROB, F, tol="1e-10"), InputTypeError,
     "tol must be a number in [0, 1) (AB13DD's relative accuracy), got str"),
    ("mode_norms tol=True", lambda: ht.mode_norms(PROB, F, tol=True), InputTypeError,
     "tol must be a number in [0, 1)"),
    ("mode_norms eigenvalues 2-D", lambda: ht.mode_norms(PROB, F, eigenvalues=np.eye(2)),
     DimensionError, "eigenvalues must be a 1-D array (or a scalar), got an array of shape (2, 2)"),
    ("mode_norms eigenvalues nan", lambda: ht.mode_norms(PROB, F, eigenvalues=[0.1, np.nan]),
     NonFiniteError, "eigenvalues must be finite"),
    ("mode_norms eigenvalues str", lambda: ht.mode_norms(PROB, F, eigenvalues="abc"),
     InputTypeError, "eigenvalues must be a 1-D numeric array"),
    ("mode_norms dedupe_rtol<0", lambda: ht.mode_norms(PROB, F, dedupe_rtol=-1.0),
     ParameterError, "dedupe_rtol must be >= 0"),
    ("mode_norms dedupe_rtol str", lambda: ht.mode_norms(PROB, F, dedupe_rtol="x"),
     InputTypeError, "dedupe_rtol must be a real number >= 0"),
    ("mode_norms progress=1", lambda: ht.mode_norms(PROB, F, progress=1), InputTypeError,
     "progress must be True, False or None, got 1"),
    ("mode_norms progress='yes'", lambda: ht.mode_norms(PROB, F, progress="yes"),
     InputTypeError, "progress must be True, False or None"),
    ("mode_norms stability_tol<0", lambda: ht.mode_norms(PROB, F, stability_tol=-1.0),
     ParameterError, "stability_tol must be None (the resolved rule) or a finite number >= 0"),
    ("mode_norms stability_tol str", lambda: ht.mode_norms(PROB, F, stability_tol="x"),
     InputTypeError, "stability_tol must be None"),
    ("norm_vs_lambda problem=None", lambda: ht.norm_vs_lambda(None, F, [0.1]),
     InputTypeError, "problem must be a hinf_tracking.TrackingProblem"),
    ("norm_vs_lambda F shape", lambda: ht.norm_vs_lambda(PROB, np.ones((3, 2)), [0.1]),
     DimensionError, "F must have shape (3, 1)"),
    ("norm_vs_lambda lambdas 2-D", lambda: ht.norm_vs_lambda(PROB, F, [[0.1, 0.2]]),
     DimensionError, "lambdas must be a 1-D array (or a scalar)"),
    ("norm_vs_lambda lambdas complex", lambda: ht.norm_vs_lambda(PROB, F, [0.1 + 1j]),
     InputTypeError, "lambdas must be real, got complex entries"),
    ("norm_vs_lambda lambdas inf", lambda: ht.norm_vs_lambda(PROB, F, [0.1, np.inf]),
     NonFiniteError, "lambdas must be finite"),
    ("norm_vs_lambda lambdas empty", lambda: ht.norm_vs_lambda(PROB, F, []),
     DimensionError, "lambdas must not be empty"),
    ("norm_vs_lambda lambdas None", lambda: ht.norm_vs_lambda(PROB, F, None),
     InputTypeError, "lambdas must be a real numeric array, got NoneType"),
    ("norm_vs_lambda tol=2", lambda: ht.norm_vs_lambda(PROB, F, [0.1], tol=2.0),
     ParameterError, "tol must be a number in [0, 1)"),
    ("norm_vs_lambda stability_tol inf",
     lambda: ht.norm_vs_lambda(PROB, F, [0.1], stability_tol=np.inf), ParameterError,
     "stability_tol must be None"),
    ("unique_eigenvalues 2-D", lambda: unique_eigenvalues(np.eye(2)), DimensionError,
     "eigenvalues must be a 1-D array"),
    ("unique_eigenvalues rtol<0", lambda: unique_eigenvalues([0.1], rtol=-1.0),
     ParameterError, "rtol must be >= 0"),
    # -- family --------------------------------------------------------------------------
    ("ModeFamily problem=None", lambda: ModeFamily(None, F), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem"),
    ("ModeFamily F shape", lambda: ModeFamily(PROB, np.ones(4)), DimensionError,
     "F must have shape (3, 1), got (4, 1)"),
    ("ModeFamily tol=1", lambda: ModeFamily(PROB, F, tol=1), ParameterError,
     "tol must be a number in [0, 1)"),
    ("ModeFamily stability_tol=-1", lambda: ModeFamily(PROB, F, stability_tol=-1),
     ParameterError, "stability_tol must be None"),
    ("ModeFamily.with_gain F shape", lambda: FAM.with_gain(np.ones((1, 3))), DimensionError,
     "F must have shape (3, 1)"),
    ("ModeFamily.matrix lam str", lambda: FAM.matrix("x"), InputTypeError,
     "lam must be a real or complex number"),
    ("ModeFamily.matrices lams 2-D", lambda: FAM.matrices(np.eye(2)), DimensionError,
     "lams must be a 1-D array"),
    ("ModeFamily.system name=3", lambda: FAM.system(0.5, name=3), InputTypeError,
     "name must be a string or None, got int"),
    ("ModeFamily.spectral_radii lams nan", lambda: FAM.spectral_radii([np.nan]),
     NonFiniteError, "lams must be finite"),
    ("ModeFamily.classify lams str", lambda: FAM.classify("a"), InputTypeError,
     "lams must be a 1-D numeric array"),
    ("ModeFamily.curve lams 2-D", lambda: FAM.curve([[0.1]]), DimensionError,
     "lams must be a 1-D array"),
    ("ModeFamily.curve progress=2", lambda: FAM.curve([0.1], progress=2), InputTypeError,
     "progress must be True, False or None"),
    ("ModeFamily.g lam None", lambda: FAM.g(None), InputTypeError,
     "lam must be a real or complex number, got NoneType"),
    ("ModeFamily.norms dedupe_rtol<0", lambda: FAM.norms(dedupe_rtol=-1), ParameterError,
     "dedupe_rtol must be >= 0"),
    ("ModeFamily.norms progress str", lambda: FAM.norms(progress="no"), InputTypeError,
     "progress must be True, False or None"),
    ("ModeFamily.network_norm progress=0", lambda: FAM.network_norm(progress=0),
     InputTypeError, "progress must be True, False or None, got 0"),
    ("ModeFamily.norm_gradient fpeak str", lambda: FAM.norm_gradient(0.5, "x"),
     InputTypeError, "fpeak must be a real number"),
    ("ModeFamily.radius_and_gradient lams empty", lambda: FAM.radius_and_gradient([]),
     DimensionError, "lams must not be empty"),
    # -- network -------------------------------------------------------------------------
    ("NetworkClosedLoop problem=None", lambda: ht.NetworkClosedLoop(None, F),
     InputTypeError, "problem must be a hinf_tracking.TrackingProblem"),
    ("NetworkClosedLoop F shape", lambda: ht.NetworkClosedLoop(PROB, np.ones((2, 1))),
     DimensionError, "F must have shape (3, 1), got (2, 1)"),
    ("NetworkClosedLoop stability_tol str", lambda: ht.NetworkClosedLoop(PROB, F, "x"),
     InputTypeError, "stability_tol must be None"),
    ("NetworkClosedLoop.family_at tol=1", lambda: NET.family_at(1.0), ParameterError,
     "tol must be a number in [0, 1)"),
    ("NetworkClosedLoop.mode_norms tol str", lambda: NET.mode_norms("x"), InputTypeError,
     "tol must be a number in [0, 1)"),
    ("NetworkClosedLoop.mode_norms progress=1", lambda: NET.mode_norms(progress=1),
     InputTypeError, "progress must be True, False or None"),
    ("NetworkClosedLoop.hinfnorm method unknown", lambda: NET.hinfnorm("fast"),
     ParameterError, "method must be one of"),
    ("NetworkClosedLoop.hinfnorm method int", lambda: NET.hinfnorm(3), InputTypeError,
     "method must be one of"),
    ("NetworkClosedLoop.hinfnorm tol=-1", lambda: NET.hinfnorm("modes", tol=-1.0),
     ParameterError, "tol must be a number in [0, 1)"),
    ("NetworkClosedLoop.hinfnorm progress str", lambda: NET.hinfnorm("modes", progress="x"),
     InputTypeError, "progress must be True, False or None"),
    ("NetworkClosedLoop.hinfnorm modes on a directed graph",
     lambda: ht.NetworkClosedLoop(DIRECTED, F).hinfnorm("modes"), TheoremNotApplicableError,
     "NetworkClosedLoop.hinfnorm(method='modes') needs an undirected follower graph"),
    ("NetworkClosedLoop.agreement tol=1", lambda: NET.agreement(tol=1.0), ParameterError,
     "tol must be a number in [0, 1)"),
    ("Agreement.agree rtol<0", lambda: NET.agreement().agree(-1.0), ParameterError,
     "rtol must be >= 0"),
    # -- topology ------------------------------------------------------------------------
    ("as_adjacency str", lambda: topology.as_adjacency("abc"), InputTypeError,
     "adjacency must be a real numeric array, got str"),
    ("as_adjacency not square", lambda: topology.as_adjacency(np.zeros((2, 3))),
     DimensionError, "adjacency must be square, got shape (2, 3)"),
    ("as_adjacency one node", lambda: topology.as_adjacency([[0.0]]), DimensionError,
     "adjacency must have the leader and at least one follower"),
    ("as_adjacency negative", lambda: topology.as_adjacency([[0, 0], [-1, 0]]), GraphError,
     "adjacency weights must be >= 0"),
    ("as_adjacency self-loop", lambda: topology.as_adjacency([[0, 0], [1, 1]]), GraphError,
     "adjacency must have no self-loops"),
    ("as_adjacency leader listens", lambda: topology.as_adjacency([[0, 1], [1, 0]]),
     GraphError, "the leader (node 0) must have no in-neighbours"),
    ("as_adjacency nan", lambda: topology.as_adjacency([[0, 0], [np.nan, 0]]),
     NonFiniteError, "adjacency must be finite"),
    ("as_adjacency complex sparse",
     lambda: topology.as_adjacency(sp.csr_matrix(np.array([[0, 0], [1j, 0]]))),
     InputTypeError, "adjacency must be a real numeric matrix"),
    ("degrees list with a self-loop", lambda: topology.degrees([[0, 0], [1, 2]]),
     GraphError, "adjacency must have no self-loops"),
    ("kappa0 str", lambda: topology.kappa0("x"), InputTypeError,
     "adjacency must be a real numeric array"),
    ("d_breve h=0", lambda: topology.d_breve(ADJ, 0.0), ParameterError, "h must be > 0"),
    ("d_breve adjacency 3-D", lambda: topology.d_breve(np.zeros((2, 2, 2)), 0.2),
     DimensionError, "adjacency must be a 2-D matrix"),
    ("unreachable_from_leader negative weight",
     lambda: topology.unreachable_from_leader(-ADJ), GraphError,
     "adjacency weights must be >= 0"),
    ("check_assumptions require_undirected=1",
     lambda: topology.check_assumptions(ADJ, require_undirected=1), InputTypeError,
     "require_undirected must be True or False, got 1"),
    ("is_follower_symmetric rtol<0", lambda: topology.is_follower_symmetric(ADJ, -1.0),
     ParameterError, "rtol must be >= 0"),
    ("follower_components None", lambda: topology.follower_components(None), InputTypeError,
     "adjacency must be a real numeric array, got NoneType"),
    ("breve_eigenvalues not square", lambda: topology.breve_eigenvalues(np.ones((2, 3))),
     DimensionError, "dbreve must be square"),
    ("breve_eigenvalues nan sparse",
     lambda: topology.breve_eigenvalues(sp.csr_matrix([[np.nan]])), NonFiniteError,
     "dbreve must be finite"),
    ("breve_eigenvalues symmetric=None", lambda: topology.breve_eigenvalues(DB, None),
     InputTypeError, "symmetric must be True or False"),
    ("breve_eigenvalues components miss a follower",
     lambda: topology.breve_eigenvalues(DB, True, [np.array([0, 1])]), DimensionError,
     "components must split the followers 0..3 into disjoint groups"),
    ("breve_eigenvalues components of floats",
     lambda: topology.breve_eigenvalues(DB, True, [np.array([0.0, 1.0, 2.0, 3.0])]),
     InputTypeError, "components[0] must be a non-empty 1-D integer index array"),
    ("breve_eigenvalues components a str",
     lambda: topology.breve_eigenvalues(DB, True, "0123"), InputTypeError,
     "components must be a list of integer index arrays"),
    ("extreme_breve_eigenvalues kappa=0",
     lambda: topology.extreme_breve_eigenvalues(DB, 0.0), ParameterError,
     "kappa must be > 0"),
    ("extreme_breve_eigenvalues tol<0",
     lambda: topology.extreme_breve_eigenvalues(DB, 3.6, tol=-1.0), ParameterError,
     "tol must be >= 0"),
    ("lambda_range h str", lambda: topology.lambda_range("0.2", 3.6), InputTypeError,
     "h must be a positive real number"),
    ("lambda_range kappa<h", lambda: topology.lambda_range(0.2, 0.1), ParameterError,
     "kappa must be >= h"),
    # -- plots ---------------------------------------------------------------------------
    ("plot_states sim=None", lambda: plots.plot_states(None, 1), InputTypeError,
     "sim must be a hinf_tracking.Simulation"),
    ("plot_states summary sim", lambda: plots.plot_states(SUMMARY, 1), DimensionError,
     "plot_states needs a full simulation (store='full')"),
    ("plot_states block=0", lambda: plots.plot_states(SIM, 0), ParameterError,
     "block must be an integer in 1..3, got 0"),
    ("plot_states block=1.0", lambda: plots.plot_states(SIM, 1.0), InputTypeError,
     "block must be an integer in 1..3"),
    ("plot_states component=1", lambda: plots.plot_states(SIM, 1, component=1),
     ParameterError, "component must be an integer in 0..0, got 1"),
    ("plot_states ax=figure", lambda: plots.plot_states(SIM, 1, ax=plt.figure()),
     InputTypeError, "ax must be a matplotlib.axes.Axes or None, got Figure"),
    ("plot_tracking_error sim=array", lambda: plots.plot_tracking_error(np.ones(3)),
     InputTypeError, "sim must be a hinf_tracking.Simulation (from hinf_tracking.simulate), got ndarray"),
    ("plot_tracking_error log=1", lambda: plots.plot_tracking_error(SIM, log=1),
     InputTypeError, "log must be True or False, got 1"),
    ("plot_tracking_error ax=list", lambda: plots.plot_tracking_error(SIM, ax=[1]),
     InputTypeError, "ax must be a matplotlib.axes.Axes or None, got list"),
    ("plot_energy gamma=0", lambda: plots.plot_energy(SIM, 0.0), ParameterError,
     "gamma must be > 0"),
    ("plot_energy gamma=nan", lambda: plots.plot_energy(SIM, np.nan), NonFiniteError,
     "gamma must be finite"),
    ("plot_energy gamma=None", lambda: plots.plot_energy(SIM, None), InputTypeError,
     "gamma must be a positive real number"),
    ("plot_energy sim=str", lambda: plots.plot_energy("sim", 1.0), InputTypeError,
     "sim must be a hinf_tracking.Simulation (from hinf_tracking.simulate), got str"),
    ("plot_energy ax=str", lambda: plots.plot_energy(SIM, 1.0, ax="ax"), InputTypeError,
     "ax must be a matplotlib.axes.Axes or None"),
    ("plot_mode_sigmas problem=None", lambda: plots.plot_mode_sigmas(None, F),
     InputTypeError, "problem must be a hinf_tracking.TrackingProblem"),
    ("plot_mode_sigmas F shape", lambda: plots.plot_mode_sigmas(PROB, np.ones((3, 3))),
     DimensionError, "F must have shape (3, 1)"),
    ("plot_mode_sigmas gamma<0", lambda: plots.plot_mode_sigmas(PROB, F, gamma=-1.0),
     ParameterError, "gamma must be > 0"),
    ("plot_mode_sigmas omega above Nyquist",
     lambda: plots.plot_mode_sigmas(PROB, F, omega=[0.1, 4.0]), ParameterError,
     "omega must stay at or below the Nyquist frequency"),
    ("plot_mode_sigmas omega not increasing",
     lambda: plots.plot_mode_sigmas(PROB, F, omega=[0.2, 0.1]), ParameterError,
     "omega must be strictly increasing"),
    ("plot_mode_sigmas omega <= 0", lambda: plots.plot_mode_sigmas(PROB, F, omega=[0.0, 1.0]),
     ParameterError, "omega must hold frequencies > 0"),
    ("plot_mode_sigmas omega 2-D", lambda: plots.plot_mode_sigmas(PROB, F, omega=np.ones((2, 2))),
     DimensionError, "omega must be a 1-D array"),
    ("plot_mode_sigmas omega nan", lambda: plots.plot_mode_sigmas(PROB, F, omega=[np.nan]),
     NonFiniteError, "omega must be finite"),
    ("plot_mode_sigmas network unknown",
     lambda: plots.plot_mode_sigmas(PROB, F, network="both"), ParameterError,
     "network must be one of 'auto', 'direct', 'modes'"),
    ("plot_mode_sigmas network=True", lambda: plots.plot_mode_sigmas(PROB, F, network=True),
     InputTypeError, "network must be one of"),
    ("plot_mode_sigmas ax=array", lambda: plots.plot_mode_sigmas(PROB, F, ax=np.ones(2)),
     InputTypeError, "ax must be a matplotlib.axes.Axes or None, got ndarray"),
    ("plot_mode_bode problem=None", lambda: plots.plot_mode_bode(None, F), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem"),
    ("plot_mode_bode index out of range", lambda: plots.plot_mode_bode(PROB, F, indices=[4]),
     ParameterError, "indices[0] must be an integer in 0..3, got 4"),
    ("plot_mode_bode index repeated", lambda: plots.plot_mode_bode(PROB, F, indices=[1, 1]),
     ParameterError, "indices must not repeat an index"),
    ("plot_mode_bode indices empty", lambda: plots.plot_mode_bode(PROB, F, indices=[]),
     DimensionError, "indices must name at least one index"),
    ("plot_mode_bode indices int", lambda: plots.plot_mode_bode(PROB, F, indices=2),
     InputTypeError, "indices must be a sequence of integers in 0..3"),
    ("plot_mode_bode index float", lambda: plots.plot_mode_bode(PROB, F, indices=[1.0]),
     InputTypeError, "indices[0] must be an integer in 0..3"),
    ("plot_mode_bode omega above Nyquist",
     lambda: plots.plot_mode_bode(PROB, F, omega=[1.0, 10.0]), ParameterError,
     "omega must stay at or below the Nyquist frequency"),
    ("plot_mode_bode ax wrong shape", lambda: plots.plot_mode_bode(PROB, F, ax=_fig_axes()),
     DimensionError, "ax must be an array of Axes of shape (6, 1), got shape (1, 1)"),
    ("plot_mode_bode ax not axes", lambda: plots.plot_mode_bode(PROB, F, ax=[1, 2]),
     InputTypeError, "ax must be an array of matplotlib.axes.Axes of shape (6, 1)"),
    ("plot_norm_vs_lambda num=0", lambda: plots.plot_norm_vs_lambda(PROB, F, num=0),
     ParameterError, "num must be a positive integer, got 0"),
    ("plot_norm_vs_lambda num=10.5", lambda: plots.plot_norm_vs_lambda(PROB, F, num=10.5),
     InputTypeError, "num must be a positive integer"),
    ("plot_norm_vs_lambda problem=None", lambda: plots.plot_norm_vs_lambda(None, F),
     InputTypeError, "problem must be a hinf_tracking.TrackingProblem"),
    ("plot_norm_vs_lambda ax=str", lambda: plots.plot_norm_vs_lambda(PROB, F, ax="a"),
     InputTypeError, "ax must be a matplotlib.axes.Axes or None, got str"),
    ("nyquist_frequency dt=0", lambda: plots.nyquist_frequency(0), ParameterError,
     "dt must be True (unspecified sampling period) or a positive sampling period"),
    ("nyquist_frequency dt=str", lambda: plots.nyquist_frequency("1"), InputTypeError,
     "dt must be a positive real number"),
    # -- cli -----------------------------------------------------------------------------
    ("run_pipeline problem=None", lambda: cli.run_pipeline(None, "out"), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem"),
    ("run_pipeline out_dir=int", lambda: cli.run_pipeline(PROB, 3), InputTypeError,
     "out_dir must be a path (str or os.PathLike), got int"),
    ("run_pipeline gamma=0", lambda: cli.run_pipeline(PROB, "out", gamma=0.0),
     ParameterError, "gamma must be > 0"),
    ("run_pipeline eps str", lambda: cli.run_pipeline(PROB, "out", eps="0.25"),
     InputTypeError, "eps must be a positive real number"),
    ("run_pipeline optimise=1", lambda: cli.run_pipeline(PROB, "out", optimise=1),
     InputTypeError, "optimise must be True or False"),
    ("run_pipeline steps=0", lambda: cli.run_pipeline(PROB, "out", steps=0), ParameterError,
     "steps must be a positive integer, got 0"),
    ("run_pipeline disturbance_steps=2.5",
     lambda: cli.run_pipeline(PROB, "out", disturbance_steps=2.5), InputTypeError,
     "disturbance_steps must be a positive integer"),
    ("run_pipeline theta0 shape", lambda: cli.run_pipeline(PROB, "out", theta0=[1.0, 2.0]),
     DimensionError, "theta0 must have shape (3,)"),
    ("run_pipeline disturbance unknown",
     lambda: cli.run_pipeline(PROB, "out", disturbance="white"), ParameterError,
     "disturbance must be one of 'paper', 'none'"),
    ("run_pipeline reference_F shape",
     lambda: cli.run_pipeline(PROB, "out", reference_F=np.ones((2, 2))), DimensionError,
     "reference_F must have shape (3, 1)"),
    ("run_pipeline printed list", lambda: cli.run_pipeline(PROB, "out", printed=[1]),
     InputTypeError, "printed must be a mapping or None"),
    ("run_pipeline printed missing keys", lambda: cli.run_pipeline(PROB, "out", printed={}),
     ParameterError, "printed must have the keys"),
    ("run_pipeline quiet=None", lambda: cli.run_pipeline(PROB, "out", quiet=None),
     InputTypeError, "quiet must be True or False"),
    ("run_pipeline figures='no'", lambda: cli.run_pipeline(PROB, "out", figures="no"),
     InputTypeError, "figures must be True or False"),
    ("main argv str", lambda: cli.main("example"), InputTypeError,
     "argv must be None or a list of strings"),
    ("main argv with an int", lambda: cli.main(["example", 3]), InputTypeError,
     "argv must be None or a list of strings"),
    # -- spec ----------------------------------------------------------------------------
    ("load_spec path=int", lambda: spec.load_spec(3), InputTypeError,
     "path must be a path (str or os.PathLike), got int"),
    ("load_spec missing file", lambda: spec.load_spec("/nonexistent/spec.toml"), SpecError,
     "cannot read spec file"),
    ("problem_from_spec list", lambda: spec.problem_from_spec([1]), SpecError,
     "spec must be a table/object, got list"),
    ("problem_from_spec missing key", lambda: spec.problem_from_spec({}), SpecError,
     "spec is missing the required key 'leader.A'"),
    ("SpecOptions spec list", lambda: spec.SpecOptions([], 3), InputTypeError,
     "spec must be a dict, got list"),
    ("SpecOptions order=0", lambda: spec.SpecOptions({}, 0), ParameterError,
     "order must be a positive integer, got 0"),
    ("SpecOptions gamma<0", lambda: spec.SpecOptions({"design": {"gamma": -1.0}}, 3),
     SpecError, "spec key 'design.gamma' must be a positive number"),
    ("SpecOptions eps=inf", lambda: spec.SpecOptions({"design": {"eps": float("inf")}}, 3),
     SpecError, "spec key 'design.eps' must be a positive number"),
    # -- certificates --------------------------------------------------------------------
    ("mode_certificate problem=None", lambda: certificates.mode_certificate(None, F, 1.0),
     InputTypeError, "problem must be a hinf_tracking.TrackingProblem"),
    ("mode_certificate F shape", lambda: certificates.mode_certificate(PROB, np.ones(2), 1.0),
     DimensionError, "F must have shape (3, 1)"),
    ("mode_certificate gamma=0", lambda: certificates.mode_certificate(PROB, F, 0.0),
     ParameterError, "gamma must be > 0"),
    ("certify_theorem2 P shape",
     lambda: certificates.certify_theorem2(PROB, np.eye(2), V3, 0.25, 1.0), DimensionError,
     "P must have shape (3, 3), got (2, 2)"),
    ("certify_theorem2 P nan",
     lambda: certificates.certify_theorem2(PROB, np.full((3, 3), np.nan), V3, 0.25, 1.0),
     NonFiniteError, "P must be finite"),
    ("certify_theorem2 V shape",
     lambda: certificates.certify_theorem2(PROB, P3, np.ones((3, 2)), 0.25, 1.0),
     DimensionError, "V must have shape (3, 1)"),
    ("certify_theorem2 eps=0", lambda: certificates.certify_theorem2(PROB, P3, V3, 0.0, 1.0),
     ParameterError, "eps must be > 0"),
    ("certify_theorem2 gamma=None",
     lambda: certificates.certify_theorem2(PROB, P3, V3, 0.25, None), InputTypeError,
     "gamma must be a positive real number"),
    ("certify_spectrum G shape",
     lambda: certificates.certify_spectrum(PROB, np.eye(2), V3, [P3], [0.1], 1.0),
     DimensionError, "G must have shape (3, 3)"),
    ("certify_spectrum W nan",
     lambda: certificates.certify_spectrum(PROB, P3, V3 * np.nan, [P3], [0.1], 1.0),
     NonFiniteError, "W must be finite"),
    ("certify_spectrum P_list a matrix",
     lambda: certificates.certify_spectrum(PROB, P3, V3, P3, [0.1], 1.0), InputTypeError,
     "P_list must be a list of (n*m0, n*m0) matrices"),
    ("certify_spectrum P_list entry shape",
     lambda: certificates.certify_spectrum(PROB, P3, V3, [np.eye(2)], [0.1], 1.0),
     DimensionError, "P_list[0] must have shape (3, 3)"),
    ("certify_spectrum lengths differ",
     lambda: certificates.certify_spectrum(PROB, P3, V3, [P3, P3], [0.1], 1.0),
     DimensionError, "P_list and lams must have the same length"),
    ("certify_spectrum lams complex",
     lambda: certificates.certify_spectrum(PROB, P3, V3, [P3], [0.1j], 1.0), InputTypeError,
     "lams must be real"),
    ("certify_spectrum gamma<0",
     lambda: certificates.certify_spectrum(PROB, P3, V3, [P3], [0.1], -1.0), ParameterError,
     "gamma must be > 0"),
    # -- the _validation helpers themselves --------------------------------------------------
    ("as_positive_int bool", lambda: v.as_positive_int(True, "k"), InputTypeError,
     "k must be a positive integer, got True"),
    ("as_positive_int numpy bool", lambda: v.as_positive_int(np.bool_(True), "k"),
     InputTypeError, "k must be a positive integer"),
    ("as_positive_int numpy 0", lambda: v.as_positive_int(np.int64(0), "k"), ParameterError,
     "k must be a positive integer, got 0"),
    ("as_tol numpy bool", lambda: v.as_tol(np.bool_(False)), InputTypeError,
     "tol must be a number in [0, 1)"),
    ("require_undirected", lambda: v.require_undirected(DIRECTED, "this function"),
     TheoremNotApplicableError,
     "this function needs an undirected follower graph: Theorem 1 decouples"),
    # -- modules owned elsewhere: what exists ----------------------------------------------
    ("hinfnorm sys=None", lambda: ht.hinfnorm(None), ht.NotLTIError,
     "hinfnorm expects a python-control LTI system"),
    ("hinfnorm tol=1", lambda: ht.hinfnorm(SYS, tol=1.0), ParameterError,
     "tol must be a number in [0, 1)"),
    ("hinfnorm tol=nan", lambda: ht.hinfnorm(SYS, tol=np.nan), ParameterError,
     "tol must be a number in [0, 1)"),
    ("hinfnorm stability_tol<0", lambda: ht.hinfnorm(SYS, stability_tol=-1.0),
     ParameterError, "stability_tol must be None"),
    ("TrackingProblem leader_A not square",
     lambda: ht.TrackingProblem(np.ones((3, 2)), 1, [[0.5]], [[1.5]], ADJ, [[1.0]],
                                np.eye(3), h=0.2), DimensionError, "leader_A must be square"),
    ("TrackingProblem m0=0",
     lambda: ht.TrackingProblem(ht.PAPER_LEADER_A, 0, [[0.5]], [[1.5]], ADJ, [[1.0]],
                                np.eye(3), h=0.2), ParameterError,
     "m0 must be a positive integer, got 0"),
    ("TrackingProblem h str",
     lambda: ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], ADJ, [[1.0]],
                                np.eye(3), h="a"), InputTypeError,
     "h must be a positive real number"),
    ("TrackingProblem C nan",
     lambda: ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], ADJ, [[1.0]],
                                np.full((3, 3), np.nan), h=0.2), NonFiniteError,
     "C must be finite"),
    ("TrackingProblem dt=0",
     lambda: ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], ADJ, [[1.0]],
                                np.eye(3), h=0.2, dt=0), ParameterError, "dt must be True"),
    ("TrackingProblem require_undirected=1",
     lambda: ht.TrackingProblem(ht.PAPER_LEADER_A, 1, [[0.5]], [[1.5]], ADJ, [[1.0]],
                                np.eye(3), h=0.2, require_undirected=1), InputTypeError,
     "require_undirected must be True or False"),
    ("synthesize gamma<0", lambda: ht.synthesize(PROB, gamma=-1.0), ParameterError,
     "gamma must be > 0"),
    ("synthesize eps=0", lambda: ht.synthesize(PROB, gamma=1.0, eps=0.0), ParameterError,
     "eps must be > 0"),
    ("synthesize method unknown", lambda: ht.synthesize(PROB, method="x"), ParameterError,
     "method must be one of"),
    ("synthesize route unknown", lambda: ht.synthesize(PROB, route="x"), ParameterError,
     "route must be one of"),
    ("synthesize max_modes=1", lambda: ht.synthesize(PROB, method="spectrum", max_modes=1),
     ParameterError, "max_modes must be an integer >= 2"),
    ("synthesize p_max<0", lambda: ht.synthesize(PROB, p_max=-1.0), ParameterError,
     "p_max must be > 0"),
    ("synthesize rtol=0", lambda: ht.synthesize(PROB, rtol=0.0), ParameterError,
     "rtol must be > 0"),
    ("synthesize time_limit<0", lambda: ht.synthesize(PROB, time_limit=-1.0), ParameterError,
     "time_limit must be > 0"),
    ("synthesize solver unknown", lambda: ht.synthesize(PROB, solver="nosuch"),
     ParameterError, "solver must be one of PICOS's solvers"),
    ("synthesize unknown option", lambda: ht.synthesize(PROB, gamma=1.0, nosuch_option=1),
     ParameterError, "unknown or invalid solver option"),
    ("tune F0 shape", lambda: ht.tune(PROB, np.ones((2, 2))), DimensionError,
     "F0 must have shape (3, 1)"),
    ("tune maxiter=0", lambda: ht.tune(PROB, F, maxiter=0), ParameterError,
     "maxiter must be a positive integer"),
    ("tune tol=2", lambda: ht.tune(PROB, F, tol=2.0, maxiter=1), ParameterError,
     "tol must be a number in [0, 1)"),
    ("tune radius_max<0", lambda: ht.tune(PROB, F, radius_max=-1.0, maxiter=1),
     ParameterError, "radius_max must be in (0, 1]"),
    ("tune on a directed graph", lambda: ht.tune(DIRECTED, F), TheoremNotApplicableError,
     "undirected follower graph"),
    ("simulate problem=None", lambda: ht.simulate(None, F, 5, np.ones(3)), InputTypeError,
     "problem must be a hinf_tracking.TrackingProblem"),
    ("simulate steps=1.5", lambda: ht.simulate(PROB, F, 1.5, np.ones(3)), InputTypeError,
     "steps must be a non-negative integer"),
    ("simulate theta0 shape", lambda: ht.simulate(PROB, F, 5, np.ones(2)), DimensionError,
     "theta0 must have shape (3,) or (3, 1)"),
    ("simulate theta0 nan", lambda: ht.simulate(PROB, F, 5, [np.nan, 1, 1]), NonFiniteError,
     "theta0 must be finite"),
    ("simulate store unknown", lambda: ht.simulate(PROB, F, 5, np.ones(3), store="x"),
     ParameterError, "store must be one of 'full', 'summary'"),
    ("simulate progress=1", lambda: ht.simulate(PROB, F, 5, np.ones(3), progress=1),
     InputTypeError, "progress must be True, False or None"),
    ("simulate disturbance shape",
     lambda: ht.simulate(PROB, F, 5, np.ones(3), disturbance=np.ones((3, 3))),
     DimensionError, "disturbance must have shape"),
]


def _gap(reason):
    return pytest.mark.xfail(strict=True, reason=reason)


#: checks still missing in modules owned elsewhere: each row fails today
GAPS = [
    pytest.param("synthesize problem=None", lambda: ht.synthesize(None), InputTypeError,
                 "problem must be a hinf_tracking.TrackingProblem",
                 marks=_gap("synthesis._check_common reads problem.is_undirected before "
                            "any as_problem check: AttributeError")),
    pytest.param("theorem2_certificate problem=None",
                 lambda: ht.theorem2_certificate(None, F, 1.0), InputTypeError,
                 "problem must be a hinf_tracking.TrackingProblem",
                 marks=_gap("synthesis._check_common: AttributeError")),
    pytest.param("synthesize method=1", lambda: ht.synthesize(PROB, method=1), InputTypeError,
                 "method must be one of",
                 marks=_gap("synthesis uses as_choice, not as_str_choice: a non-string "
                            "is a ParameterError")),
    pytest.param("synthesize max_modes='5'",
                 lambda: ht.synthesize(PROB, method="spectrum", max_modes="5"),
                 InputTypeError, "max_modes must be",
                 marks=_gap("synthesis checks max_modes by hand: a non-integer is a "
                            "ParameterError; should be as_int_in_range/as_positive_int")),
    pytest.param("synthesize warm_start=1", lambda: ht.synthesize(PROB, warm_start=1),
                 InputTypeError, "warm_start must be True or False",
                 marks=_gap("synthesis: warm_start type error raised as ParameterError; "
                            "should be as_flag")),
    pytest.param("synthesize solver=1", lambda: ht.synthesize(PROB, solver=1),
                 InputTypeError, "solver must be",
                 marks=_gap("solvers.check_solver: a non-string solver is a "
                            "ParameterError")),
    pytest.param("tune problem=None", lambda: ht.tune(None), InputTypeError,
                 "problem must be a hinf_tracking.TrackingProblem",
                 marks=_gap("tuning.tune reads problem.is_undirected first: AttributeError")),
    pytest.param("tune radius_max='x'", lambda: ht.tune(PROB, F, radius_max="x", maxiter=1),
                 InputTypeError, "radius_max must be",
                 marks=_gap("tuning.tune: float('x') raises a raw ValueError")),
    pytest.param("tune polish=1", lambda: ht.tune(PROB, F, polish=1, maxiter=1),
                 InputTypeError, "polish must be True or False",
                 marks=_gap("tuning.tune does not check polish (1 is accepted)")),
    pytest.param("hinfnorm tol str", lambda: ht.hinfnorm(SYS, tol="a"), InputTypeError,
                 "tol must be a number in [0, 1)",
                 marks=_gap("norms.check_tol raises ParameterError for a non-number; it "
                            "should delegate to _validation.as_tol")),
    pytest.param("hinfnorm tol=True", lambda: ht.hinfnorm(SYS, tol=True), InputTypeError,
                 "tol must be a number in [0, 1)",
                 marks=_gap("norms.check_tol: a bool is a ParameterError, not a type error")),
    pytest.param("hinfnorm stability_tol str", lambda: ht.hinfnorm(SYS, stability_tol="x"),
                 InputTypeError, "stability_tol must be None",
                 marks=_gap("norms._check_stability_tol raises ParameterError for a "
                            "non-number; should delegate to _validation.as_stability_tol")),
]


def _ids(rows):
    return [r[0] if isinstance(r, tuple) and not hasattr(r, "marks") else r.values[0]
            for r in rows]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.mark.parametrize("name, call, exc, fragment", ROWS + GAPS, ids=_ids(ROWS + GAPS))
def test_bad_argument_is_refused(name, call, exc, fragment):
    with pytest.raises(exc, match=re.escape(fragment)) as info:
        call()
    assert isinstance(info.value, HinfTrackingError)       # never a raw library error


def test_every_public_function_of_these_modules_has_a_row():
    """A public function added to one of these modules without a row fails here."""
    import inspect

    from hinf_tracking import modes, network

    names = " ".join(r[0] for r in ROWS)
    missing = []
    for mod in (modes, network, topology, plots, cli, spec, certificates):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and name not in names \
                    and name not in ("PROGRESS_MIN_MODES", "HINT"):
                missing.append(f"{mod.__name__}.{name}")
    assert not missing, f"public names without a bad-argument row: {missing}"


# -- what must be accepted ------------------------------------------------------------------

def test_numpy_integers_are_integers():
    assert v.as_positive_int(np.int64(5), "k") == 5
    assert type(v.as_positive_int(np.int32(5), "k")) is int
    assert v.as_nonneg_int(np.uint8(0), "k") == 0
    assert v.as_int_in_range(np.int16(2), "i", 0, 3) == 2
    assert plots.plot_norm_vs_lambda(PROB, F, num=np.int64(5)).lines[0, 0][0] \
        .get_xdata().size == 5
    sim = ht.simulate(PROB, F, np.int64(3), np.ones(3))
    assert sim.steps == 3
    # synthesize's own max_modes check accepts numpy integers
    d = ht.synthesize(PROB, gamma=1.0, method="spectrum", max_modes=np.int64(5))
    assert d.gamma == 1.0


def test_tolerances_accept_numpy_scalars_and_return_floats():
    assert v.as_tol(np.float32(0.5)) == 0.5 and type(v.as_tol(0)) is float
    assert v.as_stability_tol(np.float64(1e-9)) == 1e-9 and v.as_stability_tol(None) is None
    norms, _ = ht.mode_norms(PROB, F, tol=np.float64(1e-8), progress=np.bool_(False))
    assert norms.shape == (4,)


def test_lambdas_scalar_is_one_point_and_complex_eigenvalues_are_kept():
    assert ht.norm_vs_lambda(PROB, F, 0.5).shape == (1,)
    lam = DIRECTED.eigenvalues
    norms, _ = ht.mode_norms(DIRECTED, F, eigenvalues=lam)
    assert norms.shape == lam.shape


def test_one_message_for_an_undirected_graph_in_these_modules():
    with pytest.raises(TheoremNotApplicableError) as a:
        ht.NetworkClosedLoop(DIRECTED, F).hinfnorm("modes")
    with pytest.raises(TheoremNotApplicableError) as b:
        v.require_undirected(DIRECTED, "NetworkClosedLoop.hinfnorm(method='modes')",
                             hint="the largest mode norm is not the network norm; use "
                                  "method='direct' (or 'auto')")
    assert str(a.value) == str(b.value)
    assert v.require_undirected(PROB, "x") is PROB
