"""Certified designs.

Theorem 2's LMI and the spectrum LMI (PICOS), the numpy re-check of every
certificate, the γ bisection, balancing and lower bounds on the best γ.

The public names of its modules are re-exported here; the main ones are also
at ``hinf_tracking.*``.
"""

from . import bounds
from . import certificates
from . import design
from . import gamma_search
from . import lmi
from . import lmi_design
from . import methods
from . import network_bound
from . import optimality
from . import optimum
from . import scaling
from . import solvers
from .bounds import *  # noqa: F401,F403
from .certificates import *  # noqa: F401,F403
from .design import *  # noqa: F401,F403
from .gamma_search import *  # noqa: F401,F403
from .lmi import *  # noqa: F401,F403
from .lmi_design import *  # noqa: F401,F403
from .methods import *  # noqa: F401,F403
from .network_bound import *  # noqa: F401,F403
from .optimality import *  # noqa: F401,F403
from .optimum import *  # noqa: F401,F403
from .scaling import *  # noqa: F401,F403
from .solvers import *  # noqa: F401,F403

_MODULES = (bounds, certificates, design, gamma_search, lmi, lmi_design, methods,
            network_bound, optimality, optimum, scaling, solvers)
__all__ = list(dict.fromkeys(name for module in _MODULES for name in module.__all__))
