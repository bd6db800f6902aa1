"""Single-threaded BLAS around small dense kernels (AB13DD, batched eig, Riccati).

OpenBLAS starts its worker threads for matrices as small as 48 x 48.  On a
shared two-core machine that costs far more than it gains: SLICOT AB13DD on
a 48-state mode was measured at 0.5-1.1 s with two OpenBLAS threads on a
loaded machine and at 0.013 s with one (a 96-state system: 2-4 s against
0.05-0.09 s).  :func:`small_dense` limits every BLAS library that is loaded
(numpy's, scipy's and slycot's own OpenBLAS) to :data:`SMALL_DENSE_THREADS`
threads for the duration of a ``with`` block, through `threadpoolctl`'s
:class:`~threadpoolctl.ThreadpoolController`, and restores the previous
setting on exit.  The limit is process-wide while the block runs (BLAS has
no per-thread setting); blocks nest at no cost.

Set ``hinf_tracking._threads.SMALL_DENSE_THREADS = None`` to leave BLAS alone.
"""

import contextlib
import threading

__all__ = ["small_dense", "large_dense", "single_threaded_blas", "SMALL_DENSE_THREADS",
           "SMALL_DENSE_MIN_ORDER"]

#: BLAS threads inside :func:`small_dense` blocks (None: no limit)
SMALL_DENSE_THREADS = 1
#: systems below this order are left alone (entering a limit costs ~40 µs)
SMALL_DENSE_MIN_ORDER = 16

_state = threading.local()
_lock = threading.Lock()
_controller = None


def _get_controller():
    global _controller
    with _lock:
        if _controller is None:
            import scipy.linalg  # noqa: F401  (load every BLAS before the scan)
            import slycot  # noqa: F401
            from threadpoolctl import ThreadpoolController

            _controller = ThreadpoolController()
        return _controller


@contextlib.contextmanager
def small_dense(order=None):
    """Context manager: BLAS limited to :data:`SMALL_DENSE_THREADS` threads.

    Parameters
    ----------
    order : int, optional
        Size of the dense matrices inside the block; below
        :data:`SMALL_DENSE_MIN_ORDER` nothing is changed.  None: always limit.

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking._threads import small_dense
    >>> with small_dense(48):
    ...     w = np.linalg.eigvals(np.eye(48))
    >>> float(w.real.max())
    1.0
    """
    depth = getattr(_state, "depth", 0)
    if (SMALL_DENSE_THREADS is None or depth > 0
            or (order is not None and order < SMALL_DENSE_MIN_ORDER)):
        yield               # already limited by an enclosing block, or too small
        return
    ctl = _get_controller()
    _state.depth = 1
    _state.outside = max([lib["num_threads"] for lib in ctl.select(user_api="blas").info()],
                         default=None)
    try:
        with ctl.limit(limits=SMALL_DENSE_THREADS, user_api="blas"):
            yield
    finally:
        _state.depth = 0


@contextlib.contextmanager
def large_dense():
    """Context manager: inside a :func:`small_dense` block, BLAS back to the
    threads it had outside, for one large dense kernel (a dense LDLᵀ of
    thousands of rows inside a Lanczos window); the limit returns on exit.
    Nothing changes outside such a block.

    Examples
    --------
    >>> import numpy as np
    >>> from hinf_tracking._threads import large_dense, small_dense
    >>> with small_dense(), large_dense():
    ...     x = np.ones((600, 600)) @ np.ones((600, 600))
    >>> float(x[0, 0])
    600.0
    """
    outside = getattr(_state, "outside", None)
    if not getattr(_state, "depth", 0) or outside is None:
        yield
        return
    with _get_controller().limit(limits=outside, user_api="blas"):
        yield


def single_threaded_blas(func):
    """Decorator: run `func` inside ``small_dense()`` (its signature is kept)."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with small_dense():
            return func(*args, **kwargs)
    return wrapper
