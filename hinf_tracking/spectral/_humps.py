"""The humps of g searched by Lanczos windows on a route without counts.

Private module: its only user is
:class:`~hinf_tracking.spectral._interval_search.IntervalSearch`.
"""

import numpy as np

__all__ = ["search_windows", "MATVEC_WINDOWS_MAX", "MATVEC_WINDOW_COUNT"]

#: without counts, at most this many humps of g are searched by Lanczos
#: windows after the interval search (each a filtered Lanczos run over D̆; they
#: can only raise the lower end); every window without counts asks for at most
#: MATVEC_WINDOW_COUNT eigenvalues (memory: that many vectors of length N)
MATVEC_WINDOWS_MAX = 16
MATVEC_WINDOW_COUNT = 64


def search_windows(intervals, lower):
    """The windows searched for eigenvalues on a route without counts, from
    the settled intervals ``(a, b, sup, g(c))`` whose sup exceeds the lower end.

    Each local maximum of g(c) along contiguous intervals is a hump of g;
    the stretch around it where the sup stays at least halfway from `lower`
    to the hump's g (and g keeps falling away from the top) becomes one
    window: an eigenvalue there raises the lower end the most.  At most
    :data:`MATVEC_WINDOWS_MAX` windows, highest hump first.
    """
    if not intervals:
        return []
    intervals = sorted(intervals)
    groups, cur = [], [intervals[0]]
    for iv in intervals[1:]:
        if iv[0] <= cur[-1][1]:
            cur.append(iv)
        else:
            groups.append(cur)
            cur = [iv]
    groups.append(cur)
    out = []
    for grp in groups:
        gs = np.array([x[3] for x in grp])
        sups = np.array([x[2] for x in grp])
        m = len(grp)
        for k in range(m):
            if (k > 0 and gs[k - 1] >= gs[k]) or (k + 1 < m and gs[k + 1] > gs[k]):
                continue                          # not a local maximum of g(c)
            level = lower + 0.5 * (gs[k] - lower) if np.isfinite(lower) else -np.inf
            i = j = k
            while i > 0 and sups[i - 1] >= level and gs[i - 1] <= gs[i]:
                i -= 1
            while j + 1 < m and sups[j + 1] >= level and gs[j + 1] <= gs[j]:
                j += 1
            out.append((gs[k], grp[i][0], grp[j][1]))
    out.sort(key=lambda t: -t[0])
    return [(a, b) for _, a, b in out[:MATVEC_WINDOWS_MAX]]
