"""hinf_tracking: distributed H∞ leader-following tracking on top of python-control.

Implements and extends G. Wen and V. Ugrinovskii, "Distributed H∞ tracking
control for discrete-time multi-agent systems with a high-dimensional
leader", 52nd IEEE CDC, 2013.

Convention: node 0 is the leader and ``adjacency[i, j] > 0`` means node i
receives from node j (see :mod:`hinf_tracking.core.topology`).
"""

__version__ = "0.1.0"

import importlib

from . import _aliases, exceptions
from . import analysis, core, directed, lti, robust, simulation, spectral, synthesis, tuning
from .exceptions import *  # noqa: F401,F403  (every error class at top level)
from .core.examples import PAPER_ADJACENCY, PAPER_LEADER_A, PAPER_PRINTED, paper_example
from .analysis.family import ModeFamily
from .analysis.modes import decoupled_modes, mode_matrix, mode_norms, norm_vs_lambda
from .analysis.network import Agreement, NetworkClosedLoop
from .lti.norms import hinfnorm
from .lti.stability import is_stable, stability_report
from .core.problem import TrackingProblem
from .simulation.agents import Simulation, paper_disturbance, simulate
from .synthesis.design import Design
from .synthesis.methods import synthesize, theorem2_certificate
from .tuning.optimiser import tune
from .synthesis.bounds import single_mode_lower_bound
from .synthesis.optimum import GlobalOptimum, global_optimum
from .synthesis.network_bound import NetworkLowerBound, network_lower_bound
from .robust.robustness import link_failures
from .analysis.brackets import NormBracket
from .spectral.spectral_norm import NetworkNorm, network_norm
from .spectral.spectrum import BreveSpectrum
from .app.study import run_study
from .robust.switching import certify_switching
from .tuning.tradeoffs import tradeoff
from .directed.norm import DirectedNorm, directed_network_norm
from .directed.certificate import disk_certificate
from .directed.disk import spectral_disk
from .directed.design import DirectedDesign, disk_synthesize

__all__ = [
    "TrackingProblem", "paper_example", "PAPER_PRINTED", "PAPER_ADJACENCY",
    "PAPER_LEADER_A", "hinfnorm", "ModeFamily", "decoupled_modes", "mode_matrix",
    "mode_norms", "norm_vs_lambda", "NetworkClosedLoop", "Agreement", "Design",
    "synthesize", "theorem2_certificate", "tune", "Simulation", "paper_disturbance",
    "simulate",
    "single_mode_lower_bound", "link_failures", "NetworkNorm", "network_norm",
    "BreveSpectrum", "run_study", "certify_switching", "tradeoff", "is_stable",
    "stability_report", "NormBracket", "DirectedNorm", "directed_network_norm",
    "disk_certificate", "spectral_disk", "DirectedDesign", "disk_synthesize",
    "GlobalOptimum", "global_optimum", "NetworkLowerBound", "network_lower_bound",
    # the subpackages, one per part of the story
    "lti", "core", "analysis", "spectral", "synthesis", "directed", "tuning", "robust",
    "simulation", "app",
    "exceptions",
] + exceptions.__all__

_aliases.install()


def __getattr__(name):
    # ``ht.app`` and the old flat module names (``ht.topology``, ``ht.plots``...) are
    # imported on first access: importing the package imports neither pyplot nor the CLI
    if name == "app" or name in _aliases.ALIASES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | {"app"} | set(_aliases.ALIASES))
