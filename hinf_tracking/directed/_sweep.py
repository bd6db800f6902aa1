"""The proven sweep of [0, π] of the platoon route (:mod:`hinf_tracking.directed.platoon`),
written against a small interface so that any transfer with these bounds can use it.

A route's transfer object ``tr`` gives, at a frequency ω: ``tr.local(ω)`` (its
local data), ``tr.sigma(loc)`` (a Rayleigh quotient of σ_max, a lower bound),
``tr.cheap(loc)`` (a proven upper bound, possibly loose or inf),
``tr.proves(loc, τ)`` (True when ``σ_max <= τ`` is proven for the computed
data), ``tr.rounding(loc, τ)`` (a bound on the distance between the computed
and the true transfer matrix, given ``σ_max <= τ``) and
``tr.remainder(mid, δ, left)`` (``(δ²/2) sup ‖T''‖`` on the arc of half-width
δ around ``mid``, given the proven left end).

Arc ``[a, b]``: with T linearised at the centre, ``t ↦ ‖T₀ + t T₁‖`` is convex,
so ``sup ‖T‖ <= max(‖T(a)‖, ‖T(b)‖) + 2R`` on the arc; the arc is proven when
both ends are proven below ``γ - 2R``, ``γ = lower (1 + rtol)``.  A proven arc
stays proven when γ rises (a larger value found at an end).
"""

import numpy as np

__all__ = ["sweep"]


def _endpoint(tr, w, target, loc=None, s=None):
    """``{loc, s, tau}`` at ω = w: a proven bound τ below `target` when one is found
    (else inf), rounding included, and the Rayleigh value s (None when the cheap
    bound was enough and σ was not evaluated)."""
    loc = tr.local(w) if loc is None else loc
    if s is None:
        cheap = tr.cheap(loc)
        cheap += tr.rounding(loc, cheap)
        if cheap <= target:
            return {"loc": loc, "s": None, "tau": cheap}
        s = tr.sigma(loc)
    out = {"loc": loc, "s": s, "tau": np.inf}
    for frac in (0.05, 0.5):
        tau = s + frac * (target - s)
        if tau > s and tr.proves(loc, tau):
            out["tau"] = tau + tr.rounding(loc, tau)
            break
    return out


def sweep(tr, low, at, rtol, max_steps):
    """``(lower, upper, ω_peak, steps)`` from the lower end `low` at `at`
    (module docstring); ``upper = lower (1 + rtol)`` once [0, π] is covered, inf
    when `max_steps` arcs (or an arc narrower than 1e-15) did not suffice."""
    best = {"low": low, "at": at}

    def gamma():                           # the level to prove: rises with the lower end
        return best["low"] * (1.0 + rtol)

    def found(s, w):                       # a Rayleigh value: a lower end
        if s is not None and s > best["low"]:
            best.update(low=s, at=w)

    left = _endpoint(tr, 0.0, gamma())
    found(left["s"], 0.0)
    a, delta, steps = 0.0, 1e-4, 0
    while a < np.pi and steps < max_steps and delta > 1e-15:
        steps += 1
        b = min(a + 2.0 * delta, np.pi)
        half = 0.5 * (b - a)
        need = gamma() - 2.0 * tr.remainder(tr.local(a + half), half, left)
        if left["tau"] > need and np.isfinite(need):
            if left["s"] is None:
                left["s"] = tr.sigma(left["loc"])
                found(left["s"], a)
            again = _endpoint(tr, a, need, left["loc"], left["s"])
            if again["tau"] <= need:                   # keep the old proof otherwise
                left = again
        if left["tau"] > need:
            delta *= 0.25
            continue
        right = _endpoint(tr, b, need)
        found(right["s"], b)
        if right["tau"] <= need:
            a, left, delta = b, right, 2.0 * half
        else:
            delta = 0.25 * half
    return best["low"], (gamma() if a >= np.pi else np.inf), best["at"], steps
