"""Input checks, in one place.

Every public entry point converts and checks its arguments with the helpers
below, so that a bad argument is reported by our own exception (see
:mod:`hinf_tracking.exceptions`) with the argument's name, what was expected
and what was got, and never by numpy, scipy or picos internals.
"""

import numbers

import numpy as np
import scipy.sparse as sp

from .exceptions import DimensionError, InputTypeError, NonFiniteError, ParameterError

__all__ = []  # private module


def _shape_text(shape):
    return "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"


def as_matrix(value, name, shape=None, allow_empty=False):
    """Return `value` as a finite, real, 2-D float array.

    Scalars become 1x1 and 1-D arrays become column vectors only when the
    expected `shape` says so (a ``(k, 1)`` shape turns a length-k vector into
    a column; a ``(1, k)`` shape turns it into a row).

    Parameters
    ----------
    value : array_like
    name : str
        Argument name used in error messages.
    shape : tuple of (int or None), optional
        Expected shape; None entries are free.
    allow_empty : bool
        Whether a dimension may be zero.
    """
    if sp.issparse(value):
        value = value.toarray()
    arr = np.array(_real_array(value, name), dtype=float)     # our own copy
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        if shape is not None and shape[0] == 1 and shape[1] != 1:
            arr = arr.reshape(1, -1)
        else:
            arr = arr.reshape(-1, 1)
    elif arr.ndim > 2:
        raise DimensionError(
            f"{name} must be a 2-D matrix, got an array with {arr.ndim} dimensions "
            f"and shape {arr.shape}")
    if shape is not None:
        for want, got in zip(shape, arr.shape):
            if want is not None and want != got:
                raise DimensionError(
                    f"{name} must have shape {_shape_text(shape)}, got {arr.shape}")
    if not allow_empty and 0 in arr.shape:
        raise DimensionError(f"{name} must not be empty, got shape {arr.shape}")
    check_finite(arr, name)
    return arr


def check_finite(arr, name):
    """Raise NonFiniteError when `arr` (dense or sparse) has NaN or inf."""
    if not sp.issparse(arr) and np.isfinite(arr).all():     # the common case, one pass
        return arr
    if sp.issparse(arr):
        coo = arr.tocoo()
        bad = np.flatnonzero(~np.isfinite(coo.data))
        where = (int(coo.row[bad[0]]), int(coo.col[bad[0]])) if bad.size else None
    else:
        bad = np.argwhere(~np.isfinite(np.asarray(arr)))
        where = tuple(int(i) for i in bad[0]) if len(bad) else None
    if where is not None:
        raise NonFiniteError(
            f"{name} must be finite, got a NaN or inf entry at index {where}")
    return arr


def as_square(value, name):
    """A finite real square matrix."""
    arr = as_matrix(value, name)
    if arr.shape[0] != arr.shape[1]:
        raise DimensionError(f"{name} must be square, got shape {arr.shape}")
    return arr


def as_positive_int(value, name):
    """A strictly positive Python int (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{name} must be a positive integer, got {value!r}")
    if value <= 0:
        raise ParameterError(f"{name} must be a positive integer, got {value}")
    return int(value)


def as_nonneg_int(value, name):
    """A non-negative Python int (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{name} must be a non-negative integer, got {value!r}")
    if value < 0:
        raise ParameterError(f"{name} must be a non-negative integer, got {value}")
    return int(value)


def as_positive_float(value, name, allow_none=False):
    """A finite, strictly positive float (or None when allowed)."""
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a positive real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise NonFiniteError(f"{name} must be finite, got {value}")
    if value <= 0:
        raise ParameterError(f"{name} must be > 0, got {value}")
    return value


def as_dt(value):
    """The sampling time of a discrete-time problem: True or a positive float."""
    if value is True:
        return True
    if value is False or value is None or (isinstance(value, numbers.Real)
                                           and value == 0):
        raise ParameterError(
            "dt must be True (unspecified sampling period) or a positive sampling "
            f"period: the paper's systems are discrete-time; got {value!r}")
    return as_positive_float(value, "dt")


def as_choice(value, name, choices):
    """One of a fixed set of strings."""
    if value not in choices:
        raise ParameterError(
            f"{name} must be one of {', '.join(repr(c) for c in choices)}; got {value!r}")
    return value


def is_discrete_dt(dt):
    """Whether a python-control timebase is discrete: True or a positive number.

    ``None`` (unspecified) and ``0`` are continuous time, as in python-control's
    :func:`control.linfnorm`.

    Raises ParameterError for a NaN, infinite or negative `dt` (python-control
    accepts ``dt=nan``; reading it as continuous time would be silent).
    """
    if dt is None or dt is False:
        return False
    if dt is True:
        return True
    value = float(dt)
    if not np.isfinite(value) or value < 0:
        raise ParameterError(
            f"dt must be None or 0 (continuous time), True or a positive finite "
            f"sampling period (discrete time); got {dt!r}")
    return value > 0


def as_dt_value(dt):
    """The sampling period as a float: 1.0 for ``dt=True`` (the only conversion)."""
    return 1.0 if dt is True else float(dt)


# -- helpers for hinf_tracking.simulation.agents ------------------------------------

def _numeric_array(value, name, what):
    """`value` as a numeric ndarray (bool, int, float or complex), type-checked only;
    `what` ("a real numeric array", "a 1-D numeric array") starts every message."""
    if isinstance(value, (str, bytes)) or value is None or sp.issparse(value):
        raise InputTypeError(f"{name} must be {what}, got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except Exception as exc:  # ragged lists and the like
        raise InputTypeError(
            f"{name} must be {what}, got {type(value).__name__} "
            f"that numpy cannot read ({exc})") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number)
                                   or arr.dtype == bool):
        return arr, f"with dtype {arr.dtype}"
    return arr, None


def _real_array(value, name):
    """`value` as a real float ndarray, type-checked only (no shape or finiteness check)."""
    arr, bad = _numeric_array(value, name, "a real numeric array")
    if bad:
        raise InputTypeError(f"{name} must be a real numeric array, got "
                             f"{type(value).__name__} {bad}")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise InputTypeError(f"{name} must be real, got complex entries")
        arr = arr.real
    return arr.astype(float, copy=False)


def as_real_array(value, name):
    """Return `value` as a finite, real float ndarray of any shape (no reshaping).

    Refuses strings, None, sparse matrices, ragged or object input and complex
    entries with a non-zero imaginary part (:class:`InputTypeError`), and NaN
    or inf (:class:`NonFiniteError`).  Float64 input is not copied.
    """
    return _finite(_real_array(value, name), name)


def as_shaped_array(value, name, shapes, meaning=""):
    """:func:`as_real_array`, requiring ``arr.shape`` to be one of `shapes`.

    Nothing is reshaped: an array that merely has the right number of entries
    (a transpose, a flattened copy) is refused with :class:`DimensionError`,
    whose message names the argument, the accepted shapes (followed by
    `meaning`, a short description of the axes) and the shape received.  The
    type check comes first, then the shape, then finiteness.
    """
    arr = _real_array(value, name)
    shapes = [tuple(s) for s in shapes]
    if arr.shape not in shapes:
        want = " or ".join(str(s) for s in shapes)
        extra = f" {meaning}" if meaning else ""
        raise DimensionError(f"{name} must have shape {want}{extra}, got shape {arr.shape}")
    return _finite(arr, name)


def _finite(arr, name):
    """:func:`check_finite` with a fast path (no index search) for finite arrays."""
    if not np.isfinite(arr).all():
        check_finite(arr, name)
    return arr


def as_flag(value, name, allow_none=False):
    """True or False (numpy booleans accepted), or None when allowed."""
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    extra = ", False or None" if allow_none else " or False"
    raise InputTypeError(f"{name} must be True{extra}, got {value!r}")


def as_str_choice(value, name, choices):
    """:func:`as_choice` for strings: a non-string is an :class:`InputTypeError`."""
    if not isinstance(value, str):
        raise InputTypeError(
            f"{name} must be one of {', '.join(repr(c) for c in choices)} (a string); "
            f"got {type(value).__name__} {value!r}")
    return as_choice(value, name, choices)


# -- numerical tolerances ------------------------------------------------------

def as_tol(value, name="tol"):
    """AB13DD's relative accuracy: a real number in ``[0, 1)``.

    The one check of every ``tol`` handed to SLICOT AB13DD
    (:func:`hinf_tracking.hinfnorm`, the mode norms, the network norm).
    Booleans, strings and other non-numbers are refused with
    :class:`InputTypeError`; NaN, inf and values outside ``[0, 1)`` with
    :class:`ParameterError`.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a number in [0, 1) (AB13DD's relative "
                             f"accuracy), got {type(value).__name__} {value!r}")
    if not 0 <= value < 1:        # NaN fails both comparisons
        raise ParameterError(f"{name} must be a number in [0, 1) (AB13DD's relative "
                             f"accuracy), got {value!r}")
    return float(value)


def as_stability_tol(value, name="stability_tol"):
    """None (the resolved stability rule) or a finite number >= 0 (a fixed band)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(
            f"{name} must be None (the resolved rule) or a finite number >= 0, "
            f"got {type(value).__name__} {value!r}")
    if not np.isfinite(value) or value < 0:
        raise ParameterError(
            f"{name} must be None (the resolved rule) or a finite number >= 0, "
            f"got {value!r}")
    return float(value)


def as_nonneg_float(value, name):
    """A finite real number >= 0 (bools refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a real number >= 0, got "
                             f"{type(value).__name__} {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise NonFiniteError(f"{name} must be finite, got {value}")
    if value < 0:
        raise ParameterError(f"{name} must be >= 0, got {value}")
    return value


def as_int_in_range(value, name, low, high):
    """An integer (numpy integers accepted, bools refused) with ``low <= value <= high``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{name} must be an integer in {low}..{high}, got "
                             f"{type(value).__name__} {value!r}")
    if not low <= value <= high:
        raise ParameterError(f"{name} must be an integer in {low}..{high}, got {value}")
    return int(value)


def as_progress(value, name="progress"):
    """A progress-bar switch: None (automatic), True (always) or False (never)."""
    return as_flag(value, name, allow_none=True)


# -- vectors -------------------------------------------------------------------

def as_vector(value, name, allow_complex=False, allow_empty=False):
    """A finite 1-D float (or complex, when allowed) array; a scalar becomes length 1.

    Refuses arrays with two or more dimensions (:class:`DimensionError`,
    nothing is flattened), non-numeric input and complex entries when not
    allowed (:class:`InputTypeError`), NaN or inf (:class:`NonFiniteError`).
    """
    if allow_complex:
        arr, bad = _numeric_array(value, name, "a 1-D numeric array")
        if bad:
            raise InputTypeError(f"{name} must be a 1-D numeric array, got {bad[5:]}")
        if np.iscomplexobj(arr) and np.any(arr.imag != 0):
            arr = arr.astype(complex)
        else:
            arr = np.real(arr).astype(float)
    else:
        arr = _real_array(value, name)
    if arr.ndim > 1:
        raise DimensionError(f"{name} must be a 1-D array (or a scalar), got an array "
                             f"of shape {arr.shape}")
    arr = np.atleast_1d(arr)
    if arr.size == 0 and not allow_empty:
        raise DimensionError(f"{name} must not be empty, got shape {arr.shape}")
    return _finite(arr, name)


def as_radius(value, name="radius", allow_none=False):
    """A bound on every mode's spectral radius: a real number in (0, 1] (None when
    allowed).  The one check of ``radius`` (synthesize, the bounds, the starts,
    auto, the CLI and the spec files) and of tune's numeric ``radius_max``."""
    if value is None and allow_none:
        return None
    r = as_scalar(value, name)
    if not 0.0 < r <= 1.0:
        raise ParameterError(
            f"{name} must be in (0, 1] (a bound on every mode's spectral radius); got {r!r}")
    return r


def as_lambda_pair(lambda_range):
    """``lambda_range`` as a float pair (a, b) with -1 < a <= b < 1, or None."""
    if lambda_range is None:
        return None
    what = ("lambda_range must be a pair (a, b) of real numbers with "
            "-1 < a <= b < 1")
    if isinstance(lambda_range, (str, bytes)) or not hasattr(lambda_range, "__len__") \
            or len(lambda_range) != 2:
        raise InputTypeError(f"{what}; got {lambda_range!r}")
    for x in lambda_range:
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
            raise InputTypeError(f"{what}; got {lambda_range!r}")
    a, b = (float(x) for x in lambda_range)
    if not (np.isfinite(a) and np.isfinite(b)):
        raise NonFiniteError(f"{what}; got {lambda_range!r}")
    if not -1.0 < a <= b < 1.0:
        raise ParameterError(f"{what}; got ({a:g}, {b:g})")
    return a, b


def as_fraction(value, name, low_open=False):
    """A real number in [0, 1] (in (0, 1] with ``low_open``): a pinned fraction, an
    edge probability or a relative width (the one check of the graph generators,
    the studies and the directed norm's ``rtol``)."""
    interval = "(0, 1]" if low_open else "[0, 1]"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a real number in {interval}, got {value!r}")
    value = float(value)
    ok = (0.0 < value <= 1.0) if low_open else (0.0 <= value <= 1.0)
    if not ok:
        raise ParameterError(f"{name} must be in {interval}, got {value}")
    return value


def as_scalar(value, name, allow_complex=False):
    """A finite real (or complex, when allowed) number, returned as float or complex."""
    kind = numbers.Number if allow_complex else numbers.Real
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, kind):
        what = "a real or complex number" if allow_complex else "a real number"
        raise InputTypeError(f"{name} must be {what}, got {type(value).__name__} "
                             f"{value!r}")
    if not np.isfinite(value):
        raise NonFiniteError(f"{name} must be finite, got {value}")
    if isinstance(value, numbers.Real) or np.imag(value) == 0:
        return float(np.real(value))
    return complex(value)


def as_frequencies(value, dt, name="omega"):
    """A frequency grid: 1-D, finite, positive, strictly increasing, at most Nyquist.

    Frequencies are in rad per time unit (rad/sample for ``dt=True``); for a
    discrete-time `dt` the grid must stay at or below π/dt.
    """
    arr = as_vector(value, name)
    if np.any(arr <= 0):
        raise ParameterError(f"{name} must hold frequencies > 0 (rad per time unit), got "
                             f"min {float(arr.min()):.6g}")
    if arr.size > 1 and np.any(np.diff(arr) <= 0):
        raise ParameterError(f"{name} must be strictly increasing")
    if is_discrete_dt(dt):
        nyq = np.pi / as_dt_value(dt)
        if arr[-1] > nyq * (1 + 1e-12):
            raise ParameterError(
                f"{name} must stay at or below the Nyquist frequency π/dt = {nyq:.6g}, "
                f"got max {float(arr[-1]):.6g}")
    return arr


def as_indices(value, name, count):
    """A non-empty sequence of distinct integer indices in ``0..count-1``."""
    if isinstance(value, (str, bytes)) or isinstance(value, numbers.Number) \
            or not hasattr(value, "__iter__"):
        raise InputTypeError(f"{name} must be a sequence of integers in 0..{count - 1}, "
                             f"got {type(value).__name__} {value!r}")
    out = [as_int_in_range(i, f"{name}[{k}]", 0, count - 1) for k, i in enumerate(value)]
    if not out:
        raise DimensionError(f"{name} must name at least one index, got an empty sequence")
    if len(set(out)) != len(out):
        raise ParameterError(f"{name} must not repeat an index, got {out}")
    return out


# -- graphs and theorems -------------------------------------------------------

# -- matplotlib ----------------------------------------------------------------

def as_axes(value, name="ax"):
    """None or a single ``matplotlib.axes.Axes``."""
    if value is None:
        return None
    from matplotlib.axes import Axes

    if not isinstance(value, Axes):
        raise InputTypeError(f"{name} must be a matplotlib.axes.Axes or None, got "
                             f"{type(value).__name__}")
    return value


def as_axes_array(value, shape, name="ax"):
    """None or an array of ``matplotlib.axes.Axes`` of exactly `shape`.

    A single Axes is accepted when `shape` is ``(1, 1)``.  Returned as a 2-D
    object array.
    """
    if value is None:
        return None
    from matplotlib.axes import Axes

    if isinstance(value, Axes):
        value = [[value]]
    arr = np.array(value, dtype=object)
    if arr.ndim == 1 and len(shape) == 2 and shape[1] == 1:
        arr = arr.reshape(-1, 1)
    if not all(isinstance(a, Axes) for a in arr.ravel()) or arr.size == 0:
        raise InputTypeError(f"{name} must be an array of matplotlib.axes.Axes of shape "
                             f"{tuple(shape)}, or None; got {type(value).__name__}")
    if arr.shape != tuple(shape):
        raise DimensionError(f"{name} must be an array of Axes of shape {tuple(shape)}, "
                             f"got shape {arr.shape}")
    return arr


def as_path(value, name="path"):
    """A file-system path: a str or an ``os.PathLike``, returned as str."""
    import os

    if isinstance(value, bool) or not isinstance(value, (str, os.PathLike)):
        raise InputTypeError(f"{name} must be a path (str or os.PathLike), got "
                             f"{type(value).__name__} {value!r}")
    return os.fspath(value)
