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
    if isinstance(value, (str, bytes)) or value is None:
        raise InputTypeError(
            f"{name} must be a real numeric array, got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except Exception as exc:  # ragged lists and the like
        raise InputTypeError(
            f"{name} must be a real numeric array, got {type(value).__name__} "
            f"that numpy cannot read ({exc})") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number)
                                   or arr.dtype == bool):
        raise InputTypeError(
            f"{name} must be a real numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise InputTypeError(f"{name} must be real, got complex entries")
        arr = arr.real
    arr = arr.astype(float)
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


def as_gain(F, problem, name="F"):
    """The estimator gain F as an (n*m0, m_y) float array for `problem`."""
    return as_matrix(F, name, shape=(problem.order, problem.m_y))


def is_discrete_dt(dt):
    """Whether a python-control timebase is discrete: True or a positive number.

    ``None`` (unspecified) and ``0`` are continuous time, as in python-control's
    :func:`control.linfnorm`.
    """
    if dt is None or dt is False:
        return False
    return dt is True or float(dt) > 0


def as_dt_value(dt):
    """The sampling period as a float: 1.0 for ``dt=True`` (the only conversion)."""
    return 1.0 if dt is True else float(dt)


# -- helpers for hinf_tracking.simulate --------------------------------------

def _real_array(value, name):
    """`value` as a real float ndarray, type-checked only (no shape or finiteness check)."""
    if isinstance(value, (str, bytes)) or value is None or sp.issparse(value):
        raise InputTypeError(
            f"{name} must be a real numeric array, got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except Exception as exc:  # ragged lists and the like
        raise InputTypeError(
            f"{name} must be a real numeric array, got {type(value).__name__} "
            f"that numpy cannot read ({exc})") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number)
                                   or arr.dtype == bool):
        raise InputTypeError(
            f"{name} must be a real numeric array, got {type(value).__name__} "
            f"with dtype {arr.dtype}")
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


def as_problem(value, name="problem"):
    """A :class:`hinf_tracking.TrackingProblem` (anything else: InputTypeError)."""
    from .problem import TrackingProblem   # late import: problem imports this module

    if not isinstance(value, TrackingProblem):
        raise InputTypeError(
            f"{name} must be a hinf_tracking.TrackingProblem, got {type(value).__name__}")
    return value
