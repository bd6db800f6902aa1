"""Progress bars: one meaning of ``progress=`` for every loop of the package.

``progress=True`` always shows a bar, ``False`` never does, and ``None`` (the
default everywhere) shows one only when the work is large (more than the
caller's ``threshold`` items, or of unknown size) *and* standard error is a
terminal.  The bar is tqdm's when tqdm is installed (an optional dependency)
and otherwise a plain line on standard error, rewritten in place at most
every half second.
"""

import sys
import time

__all__ = ["progress_bar", "progress_iter", "wants_bar"]


def wants_bar(progress, total=None, threshold=0):
    """Whether a loop of `total` items (None: unknown) shows a bar for `progress`."""
    if progress is False:
        return False
    if progress is True:
        return True
    if total is not None and total <= threshold:
        return False
    return bool(getattr(sys.stderr, "isatty", lambda: False)())


class _Plain:
    """A minimal bar on standard error, for machines without tqdm."""

    def __init__(self, total=None, desc="", unit="it", initial=0):
        self.total, self.desc, self.unit, self.n = total, desc, unit, initial
        self._shown = 0.0

    def update(self, k=1):
        self.n += k
        now = time.monotonic()
        if now - self._shown >= 0.5:
            self._shown = now
            of = f"/{self.total}" if self.total is not None else ""
            sys.stderr.write(f"\r{self.desc}: {self.n}{of} {self.unit}")
            sys.stderr.flush()

    def close(self):
        if self._shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


class _Null:
    def update(self, k=1):
        pass

    def close(self):
        pass


class _Bar:
    """Context manager around a tqdm bar, a plain one, or nothing."""

    def __init__(self, bar):
        self.bar = bar

    def update(self, k=1):
        self.bar.update(k)

    def close(self):
        self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def progress_bar(progress, *, total=None, threshold=0, desc="", unit="it", initial=0):
    """A bar with ``update(k)`` and ``close()`` (also a context manager).

    Parameters
    ----------
    progress : None, True or False
        See the module docstring.
    total : int or None
        Items in the loop (None: unknown).
    threshold : int
        With ``progress=None``, loops of at most this many items show no bar.
    desc, unit : str
    initial : int
        Items already done (a resumed study).
    """
    if not wants_bar(progress, total, threshold):
        return _Bar(_Null())
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return _Bar(_Plain(total, desc, unit, initial))
    return _Bar(tqdm(total=total, desc=desc, unit=unit, initial=initial, file=sys.stderr,
                     leave=False))


def progress_iter(iterable, progress, *, total=None, threshold=0, desc="", unit="it"):
    """`iterable`, advancing a bar (:func:`progress_bar`) as it is consumed."""
    if not wants_bar(progress, total, threshold):
        return iterable
    return _iterate(iterable, progress_bar(True, total=total, desc=desc, unit=unit))


def _iterate(iterable, bar):
    with bar:
        for item in iterable:
            yield item
            bar.update(1)
