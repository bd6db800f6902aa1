"""One LTI system: stability and the H∞ norm.

The stability rule (a pole is on the boundary only when the boundary meets the
rounding-level pseudospectrum), `hinfnorm` on top of SLICOT's AB13DD, the peak
polish, the level-set test and bracket of the H∞ norm, and the
Riccati/observer gain every design start uses.  Nothing here
knows about graphs or agents.

The public names of its modules are re-exported here; the main ones are also
at ``hinf_tracking.*``.
"""

from . import level_set
from . import norms
from . import riccati
from . import stability
from .level_set import *  # noqa: F401,F403
from .norms import *  # noqa: F401,F403
from .riccati import *  # noqa: F401,F403
from .stability import *  # noqa: F401,F403

_MODULES = (level_set, norms, riccati, stability)
__all__ = list(dict.fromkeys(name for module in _MODULES for name in module.__all__))
