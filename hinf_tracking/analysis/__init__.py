"""Modes and network norms of one design.

Theorem 1's decoupled modes Â − (1−λ)FC̃ as a `ModeFamily`, the per-mode
`control.StateSpace` objects, the stacked `NetworkClosedLoop`, and the bracket
type of a norm that may be known only to an interval.

The public names of its modules are re-exported here; the main ones are also
at ``hinf_tracking.*``.
"""

from . import brackets
from . import family
from . import modes
from . import network
from . import stacked
from .brackets import *  # noqa: F401,F403
from .family import *  # noqa: F401,F403
from .modes import *  # noqa: F401,F403
from .network import *  # noqa: F401,F403
from .stacked import *  # noqa: F401,F403

_MODULES = (brackets, family, modes, network, stacked)
__all__ = list(dict.fromkeys(name for module in _MODULES for name in module.__all__))
