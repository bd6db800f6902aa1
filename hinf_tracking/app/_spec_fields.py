"""Checking one value of a spec against its :class:`~hinf_tracking.app.schema.Key`.

The helpers of :mod:`hinf_tracking.app.schema`: :func:`check_value` (the type,
range and finiteness of one value, by the key's kind), :func:`did_you_mean`
(the error of an unknown key), :func:`short` (a value as a message shows it)
and :func:`matrix_at` (a checked matrix as an array).  Every error is a
one-line :class:`SpecError` naming the full dotted key.
"""

import difflib
import math
import numbers
import os
import re
import reprlib
import sys

import numpy as np

from ..exceptions import SpecError

_REPR = reprlib.Repr()
_REPR.maxstring, _REPR.maxother, _REPR.maxlist, _REPR.maxlevel = 40, 40, 6, 3

#: the largest integer a spec may give (an int64)
INT_MAX = 2 ** 63 - 1
#: the study schedulers that run on this machine (always allowed in a spec)
LOCAL_SCHEDULERS = ("serial", "threads", "processes")
#: a scheduler address: ``scheme://host:port`` or ``host:port``
ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx)://)?[A-Za-z0-9_.\-\[\]:]+:\d{1,5}$")


def short(value):
    """`value` as an error message shows it: short, one line, JSON/TOML spelling.

    Parameters
    ----------
    value : object

    Returns
    -------
    str
    """
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return _REPR.repr(value)


def join(path, name):
    """``"path.name"``, or `name` at the top level (`path` empty).

    Parameters
    ----------
    path, name : str

    Returns
    -------
    str
    """
    return f"{path}.{name}" if path else name


def _close(name, candidates):
    """The candidate `name` most likely means: same letters in another case, a
    close spelling (difflib), or a candidate that starts with `name`; or None."""
    lower = {c.lower(): c for c in candidates}
    if name.lower() in lower:
        return lower[name.lower()]
    match = difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.6)
    if match:
        return lower[match[0]]
    return next((c for c in candidates if name and c.lower().startswith(name.lower())), None)


def did_you_mean(path, name, keys, all_dotted):
    """The error of an unknown key `name` in the table at `path`.

    Parameters
    ----------
    path : str
        The dotted path of the table (``""``: the top level).
    name : str
        The unknown key.
    keys : iterable of str
        The keys of that table.
    all_dotted : list of str
        Every dotted key of the schema, for a suggestion from another table.

    Returns
    -------
    SpecError
        ``spec key 'design.gama' is unknown; did you mean 'design.gamma'? ...``.
    """
    keys = list(keys)
    shown, where = join(path, name), (f"[{path}]" if path else "the top level")
    if "." in name:                                 # a JSON key with a dot in it
        head, name = shown.rsplit(".", 1)
        if shown in all_dotted:
            return SpecError(f"spec key {shown!r} is one key with a dot in its name: nest "
                             f"it, {head} = {{{name} = ...}} ({{\"{head}\": {{\"{name}\": "
                             f"...}}}} in JSON)")
        tails = [d.rsplit(".", 1)[1] for d in all_dotted if d.startswith(head + ".")]
        guess = _close(name, tails)
        guess = f"{head}.{guess}" if guess else None
    else:
        guess = _close(name, keys)
        guess = join(path, guess) if guess else None
    if guess is None and not path:
        guess = _close(name, all_dotted)
    if guess is None:
        tails = {d.rsplit(".", 1)[-1]: d for d in all_dotted if "." in d}
        tail = _close(name, tails)
        guess = tails[tail] if tail else None
    hint = f"; did you mean {guess!r}?" if guess else ""
    if "." in shown[len(path) + 1 if path else 0:]:
        hint += " (a dotted name is one key in JSON, not a path)"
    return SpecError(f"spec key {shown!r} is unknown{hint} ({where} takes {', '.join(keys)})")


def _range_phrase(key, integer):
    """``"a positive integer"``, ``"a number in (0, 1]"``...: what a value must be."""
    lo, hi, noun = key.low, key.high, "integer" if integer else "number"
    if lo is None and hi is None:
        return "an integer" if integer else "a finite number"
    if hi is None:
        if lo == 0:
            return f"a positive {noun}" if key.low_open else f"a non-negative {noun}"
        if integer and lo == 1:
            return "a positive integer"
        return f"{'an' if integer else 'a'} {noun} {'>' if key.low_open else '>='} {lo:g}"
    if integer:
        return f"an integer from {lo:g} to {hi:g}"
    return (f"a number in {'(' if key.low_open else '['}{lo:g}, {hi:g}"
            f"{')' if key.high_open else ']'}")


def _in_range(key, x):
    if key.low is not None and (x < key.low or key.low_open and x == key.low):
        return False
    return key.high is None or (x < key.high or not key.high_open and x == key.high)


def _is_number(x):
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _finite(x):
    """`x` is a float or an int that a float can hold (TOML and JSON integers are
    unbounded), neither NaN nor inf."""
    if isinstance(x, numbers.Integral):
        return abs(x) <= sys.float_info.max
    return math.isfinite(x)


def _number(key, value, dotted, integer=False):
    """A number (an integer, at most 2**63 - 1) in the key's range; NaN and inf refused."""
    unit = f" ({key.unit})" if key.unit not in ("1", "") else ""
    ok = (isinstance(value, numbers.Integral) if integer else _is_number(value)) \
        and not isinstance(value, bool)
    big = ok and integer and abs(value) > INT_MAX
    if big or not (ok and _finite(value) and _in_range(key, value)):
        raise SpecError(f"spec key {dotted!r} must be {_range_phrase(key, integer)}{unit}"
                        f"{', at most 2**63 - 1' if big else ''}, got {short(value)}")


def _entries(key, rows, dotted):
    """Every entry of a list (of rows) is a finite number in the key's range."""
    for i, row in enumerate(rows):
        for j, x in enumerate(row if isinstance(row, list) else [row]):
            where = f"{dotted}[{i}][{j}]" if isinstance(row, list) else f"{dotted}[{i}]"
            _number(key, x, where)


def _matrix(key, value, dotted):
    if _is_number(value):
        return _number(key, value, dotted)
    ok = isinstance(value, list) and value and all(isinstance(r, list) and r for r in value)
    if not ok:
        raise SpecError(f"spec key {dotted!r} must be a number or a non-empty list of rows "
                        f"of numbers (a matrix), got {short(value)}")
    _entries(key, value, dotted)
    lengths = {len(row) for row in value}
    if len(lengths) != 1:
        raise SpecError(f"spec key {dotted!r} must have rows of equal length, got lengths "
                        f"{sorted(lengths)}")


def _vector(key, value, dotted):
    if not (isinstance(value, list) and value) or any(isinstance(x, list) for x in value):
        raise SpecError(f"spec key {dotted!r} must be a non-empty list of numbers, got "
                        f"{short(value)}")
    if key.length is not None and len(value) != key.length:
        raise SpecError(f"spec key {dotted!r} must be a list of {key.length} numbers, got "
                        f"{short(value)}")
    _entries(key, value, dotted)


def _edges(value, dotted, table):
    """``graph.edges``: [from, to(, weight)] rows naming nodes 0..N-1, no loops,
    nothing into the leader, no link given twice with two weights."""
    if not isinstance(value, list):
        raise SpecError(f"spec key {dotted!r} must be a list of [from, to] or "
                        f"[from, to, weight] rows, got {short(value)}")
    nodes = table.get("nodes")
    mirror = table.get("undirected_followers", not table.get("directed", False)) is True
    seen = {}
    for k, edge in enumerate(value):
        if not (isinstance(edge, list) and len(edge) in (2, 3)):
            raise SpecError(f"spec key '{dotted}[{k}]' must be [from, to] or "
                            f"[from, to, weight], got {short(edge)}")
        for i in (0, 1):
            x = edge[i]
            if not (isinstance(x, numbers.Integral) and not isinstance(x, bool)
                    and 0 <= x < nodes):
                raise SpecError(f"spec key '{dotted}[{k}][{i}]' must be an integer node id "
                                f"from 0 to {nodes - 1} (graph.nodes = {nodes}), got "
                                f"{short(x)}")
        u, v = int(edge[0]), int(edge[1])
        if len(edge) == 3:
            x = edge[2]
            if not (_is_number(x) and _finite(x) and x > 0):
                raise SpecError(f"spec key '{dotted}[{k}][2]' must be a positive weight "
                                f"(leave the edge out for none), got {short(x)}")
        if u == v or v == 0:
            raise SpecError(f"spec key '{dotted}[{k}]' must join two nodes and not point "
                            f"into the leader (node 0 only sends), got {short(edge)}")
        w = float(edge[2]) if len(edge) == 3 else 1.0
        for pair in [(u, v)] + ([(v, u)] if mirror and u != 0 else []):
            if pair in seen and seen[pair][1] != w:
                raise SpecError(f"spec key '{dotted}[{k}]' gives the link {u}-{v} weight "
                                f"{w:g}, but '{dotted}[{seen[pair][0]}]' gave it "
                                f"{seen[pair][1]:g}")
            seen[pair] = (k, w)


def _relpath(value, dotted):
    ok = isinstance(value, str) and value.strip() and "\0" not in value \
        and not os.path.isabs(value) and ".." not in value.replace("\\", "/").split("/")
    if not ok or os.path.normpath(value) == ".":
        raise SpecError(f"spec key {dotted!r} must be a relative path inside the output "
                        f"directory (e.g. \"study.parquet\"), got {short(value)}")


def _case_table(case, dotted, case_keys, all_dotted):
    """One entry of ``study.cases``: known keys, n_followers, each value checked."""
    if not isinstance(case, dict):
        raise SpecError(f"spec key {dotted!r} must be a table of case keys "
                        f"(e.g. {{n_followers = 6, seed = 1}}), got {short(case)}")
    for name in case:
        if not isinstance(name, str) or name not in case_keys:
            raise did_you_mean(dotted, str(name), case_keys, all_dotted)
    for name in getattr(case, "duplicates", ()):
        raise SpecError(f"spec key '{dotted}.{name}' is given twice in one JSON object")
    if "n_followers" not in case:
        raise SpecError(f"spec key {dotted!r} needs 'n_followers'")
    for name, value in case.items():
        check_value(case_keys[name], value, f"{dotted}.{name}", case, case_keys)


def _choice(key, value, dotted):
    if not (isinstance(value, str) and value in key.choices):
        raise SpecError(f"spec key {dotted!r} must be "
                        + " or ".join(f'"{c}"' for c in key.choices) + f", got {short(value)}")


def check_value(key, value, dotted, table, case_keys):
    """Check one value against its key (type, range, finiteness), by the key's kind.

    Parameters
    ----------
    key : hinf_tracking.app.schema.Key
    value : object
    dotted : str
        The full dotted key, for the message.
    table : dict
        The table holding the value (``graph.edges`` reads ``graph.nodes``).
    case_keys : dict of str to Key
        The schema of one study case (for ``"cases"`` and ``"grid"`` keys).

    Raises
    ------
    SpecError
        The value does not fit; the message names `dotted` (or an entry of it).
    """
    kind = key.kind
    if kind == "bool" and not isinstance(value, bool):
        raise SpecError(f"spec key {dotted!r} must be true or false, got {short(value)}")
    if kind in ("integer", "number"):
        _number(key, value, dotted, integer=kind == "integer")
    elif kind == "choice":
        _choice(key, value, dotted)
    elif kind == "matrix":
        _matrix(key, value, dotted)
    elif kind == "vector":
        _vector(key, value, dotted)
    elif kind == "edges":
        _edges(value, dotted, table)
    elif kind == "dt" and value is not True:
        if not (_is_number(value) and _finite(value) and value > 0):
            raise SpecError(f"spec key {dotted!r} must be true or a positive sampling period "
                            f"(s), got {short(value)}")
    elif kind == "scheduler" and not (isinstance(value, str) and (
            value in LOCAL_SCHEDULERS or ADDRESS.match(value))):
        raise SpecError(f"spec key {dotted!r} must be \"serial\", \"threads\", \"processes\" "
                        f"or a scheduler address (\"tcp://host:8786\"), got {short(value)}")
    elif kind == "relpath":
        _relpath(value, dotted)
    elif kind == "cases":
        if not (isinstance(value, list) and value):
            raise SpecError(f"spec key {dotted!r} must be a non-empty list of tables "
                            f"(e.g. [{{n_followers = 6, seed = 1}}]), got {short(value)}")
        names = [f"study.cases.{k}" for k in case_keys]
        for i, case in enumerate(value):
            _case_table(case, f"{dotted}[{i}]", case_keys, names)
    elif kind == "grid":
        values = value if isinstance(value, list) else [value]
        if not values:
            raise SpecError(f"spec key {dotted!r} must not be an empty list")
        for i, v in enumerate(values):
            check_value(case_keys[key.case], v,
                        f"{dotted}[{i}]" if isinstance(value, list) else dotted, {}, case_keys)


def matrix_at(spec, dotted):
    """The checked matrix at `dotted` as a float array (a number is 1 x 1), or None.

    Parameters
    ----------
    spec : dict
        A spec that passed :func:`hinf_tracking.app.schema.check_spec`.
    dotted : str
        ``"section.key"``.

    Returns
    -------
    ndarray or None
    """
    section, _, name = dotted.partition(".")
    value = spec.get(section, {}).get(name)
    if value is None:
        return None
    return np.array([[float(value)]] if _is_number(value) else value, dtype=float)
