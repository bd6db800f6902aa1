"""The result types of :mod:`hinf_tracking.spectral.spectrum`.

:class:`Enclosure`, :class:`Inertia`, :class:`WindowEigenvalues` and
:class:`BlockInfo` are defined here, apart from the oracle, so that the private
modules that build them (``_blocks``) need not import ``spectrum``; they are
re-exported by :mod:`hinf_tracking.spectral.spectrum` and documented there.
"""

import dataclasses

import numpy as np

__all__ = ["Enclosure", "Inertia", "WindowEigenvalues", "BlockInfo", "combine_enclosures",
           "joined_hows"]


@dataclasses.dataclass(frozen=True)
class Enclosure:
    """An interval ``[lo, hi]`` that contains one quantity, and how we know.

    Attributes
    ----------
    lo, hi : float
        The bounds.  When ``rigorous`` is True the quantity certainly lies in
        ``[lo, hi]`` (up to the stated rounding allowances); otherwise one of
        the two bounds is an estimate, as ``how`` says.
    value : float
        Best estimate of the quantity.
    how : str
        Which argument gives each bound.
    rigorous : bool
    """

    lo: float
    hi: float
    value: float
    how: str
    rigorous: bool

    @property
    def width(self):
        """``hi - lo``."""
        return self.hi - self.lo

    def __contains__(self, x):
        return self.lo <= x <= self.hi


@dataclasses.dataclass(frozen=True)
class Inertia:
    """Sylvester inertia of ``D̆ - x I``: eigenvalues below, at and above x.

    Attributes
    ----------
    negative, zero, positive : int
        Numbers of eigenvalues ``< x``, ``== x`` and ``> x`` of a matrix
        within ``margin`` (2-norm) of D̆.
    margin : float
        The counts are exact for D̆ itself whenever no eigenvalue of D̆ lies
        within ``margin`` of x (Weyl's theorem).
    how : str
    """

    negative: int
    zero: int
    positive: int
    margin: float
    how: str


@dataclasses.dataclass(frozen=True, eq=False)
class WindowEigenvalues:
    """Eigenvalues of D̆ found in a window ``[a, b]``, with multiplicity.

    Attributes
    ----------
    values : ndarray
        Ascending.
    errors : ndarray
        ``errors[k]`` bounds ``|values[k] - λ|`` for distinct eigenvalues λ
        (Kahan's theorem; dense route: the backward-error bound).
    count : int or None
        Exact number of eigenvalues in ``[a, b]`` from inertia counts (None on
        the matvec route).  When an end of the window sat on an eigenvalue (or
        its count had a wide margin) the window was widened slightly, and
        ``count`` and ``values`` are those of the wider window, which ``how``
        names (``"widened to [a', b']"``).
    complete : bool
        True when ``len(values) == count`` and every value is farther from the
        window's ends than its error plus the count margin, which proves that
        no eigenvalue was missed or counted twice.
    how : str
    """

    values: np.ndarray
    errors: np.ndarray
    count: object
    complete: bool
    how: str

    def __len__(self):
        return len(self.values)


@dataclasses.dataclass(frozen=True)
class BlockInfo:
    """One diagonal block of D̆ (a union of follower components).

    Attributes
    ----------
    size : int
        Rows of the block (for the dense route: all dense components together).
    components : int
        Follower components in the block.
    route : str
        One of :data:`ROUTES`.
    reason : str
    bandwidth, envelope : int or None
        Reverse Cuthill-McKee bandwidth and envelope (sparse blocks only).
    fill : int or None
        Entries of the LDLᵀ factor L in the fill-reducing order (blocks whose
        symbolic analysis was done).
    flops : float or None
        ``Σ_k c_k²`` (c_k: column counts of L), the work of one numeric
        factorisation, from the same symbolic analysis.
    tail_flops : float or None
        The share of `flops` in L's dense trailing block, when the
        factorisation computes it by dense LDLᵀ (BLAS 3); None otherwise.
    factorisable : bool
        On the matvec route: whether a factorisation within the fill budget
        exists all the same (the flop budget turned it down).
    """

    size: int
    components: int
    route: str
    reason: str
    bandwidth: object = None
    envelope: object = None
    fill: object = None
    flops: object = None
    tail_flops: object = None
    factorisable: bool = False


def combine_enclosures(encls, k, pick):
    """Enclosure of the min (max: `pick`) over blocks of quantities with
    enclosures `encls`; the value of block k."""
    lo = pick(e.lo for e in encls)
    hi = pick(e.hi for e in encls)
    return Enclosure(float(lo), float(hi), float(encls[k].value),
                     joined_hows(e.how for e in encls), all(e.rigorous for e in encls))


def joined_hows(hows):
    """The distinct ``how`` texts, in order of first appearance, joined by "; "."""
    return "; ".join(dict.fromkeys(hows))
