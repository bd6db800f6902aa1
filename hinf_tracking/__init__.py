"""hinf_tracking: distributed H∞ leader-following tracking on top of python-control.

Implements and extends G. Wen and V. Ugrinovskii, "Distributed H∞ tracking
control for discrete-time multi-agent systems with a high-dimensional
leader", 52nd IEEE CDC, 2013.

Convention: node 0 is the leader and ``adjacency[i, j] > 0`` means node i
receives from node j (see :mod:`hinf_tracking.topology`).
"""

__version__ = "0.1.0"

import importlib

from . import (bounds, certificates, exceptions, family, graphs, robustness, scaling,
               simulation, spectral_norm, spectrum, stability, starts, study, switching,
               topology, tradeoffs, tuning)
from .exceptions import *  # noqa: F401,F403  (every error class at top level)
from .examples import PAPER_ADJACENCY, PAPER_LEADER_A, PAPER_PRINTED, paper_example
from .family import ModeFamily
from .modes import decoupled_modes, mode_matrix, mode_norms, norm_vs_lambda
from .network import Agreement, NetworkClosedLoop
from .norms import hinfnorm
from .stability import is_stable, stability_report
from .problem import TrackingProblem
from .simulation import Simulation, paper_disturbance, simulate
from .design import Design
from .synthesis import synthesize, theorem2_certificate
from .tuning import tune
from .bounds import single_mode_lower_bound
from .robustness import link_failures
from .brackets import NormBracket
from .spectral_norm import NetworkNorm, network_norm
from .spectrum import BreveSpectrum
from .study import run_study
from .switching import certify_switching
from .tradeoffs import tradeoff

__all__ = [
    "TrackingProblem", "paper_example", "PAPER_PRINTED", "PAPER_ADJACENCY",
    "PAPER_LEADER_A", "hinfnorm", "ModeFamily", "decoupled_modes", "mode_matrix",
    "mode_norms", "norm_vs_lambda", "NetworkClosedLoop", "Agreement", "Design",
    "synthesize", "theorem2_certificate", "tune", "Simulation", "paper_disturbance",
    "simulate", "exceptions", "topology", "family", "certificates", "tuning",
    "single_mode_lower_bound", "link_failures", "NetworkNorm", "network_norm",
    "BreveSpectrum", "run_study", "certify_switching", "tradeoff", "bounds", "graphs",
    "robustness", "scaling", "spectral_norm", "spectrum", "starts", "study", "switching",
    "stability", "is_stable", "stability_report", "NormBracket", "simulation", "tradeoffs",
] + exceptions.__all__

#: submodules imported on first attribute access (``ht.plots`` needs no import of
#: its own; importing the package does not import matplotlib's pyplot or the CLI)
_LAZY_SUBMODULES = ("plots", "cli", "spec")


def __getattr__(name):
    if name in _LAZY_SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY_SUBMODULES))
