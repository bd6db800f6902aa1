"""Directed follower graphs: stability, the exact network norm, certified designs.

Theorem 1 needs an undirected follower graph.  This part of the story covers
the rest: generators of platoons and digraphs, stability through the complex
modes, the norm of the stacked network (exact, or a proven bracket), the
Θ-weighted disk certificate and the designs built on it, and the per-link
transfer that decides string stability.

The public names of its modules are re-exported here; the main ones are also
at ``hinf_tracking.*``.
"""

from . import auto
from . import certificate
from . import design
from . import digraphs
from . import disk
from . import links
from . import norm
from . import periodic
from . import platoon
from . import stability
from . import tune
from .auto import *  # noqa: F401,F403
from .certificate import *  # noqa: F401,F403
from .design import *  # noqa: F401,F403
from .digraphs import *  # noqa: F401,F403
from .disk import *  # noqa: F401,F403
from .links import *  # noqa: F401,F403
from .norm import *  # noqa: F401,F403
from .periodic import *  # noqa: F401,F403
from .platoon import *  # noqa: F401,F403
from .stability import *  # noqa: F401,F403
from .tune import *  # noqa: F401,F403

_MODULES = (auto, certificate, design, digraphs, disk, links, norm, periodic, platoon,
            stability, tune)
__all__ = list(dict.fromkeys(name for module in _MODULES for name in module.__all__))
