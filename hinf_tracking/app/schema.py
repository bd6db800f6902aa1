"""The schema of a design spec, in one place: every section and key, its type, range and unit.

:data:`SCHEMA` maps each section (and the top-level key ``dt``) to its
:class:`Table` of :class:`Key` entries; :func:`check_spec` checks a spec dict
against it before anything is built, and :func:`describe` renders it as the
reference that ``hinf-tracking schema`` prints.  The module docstring of
:mod:`hinf_tracking.app.spec` shows the same keys as a worked example (a test
keeps the two in sync).

What :func:`check_spec` refuses, each with a :class:`~hinf_tracking.exceptions.SpecError`
that names the full dotted key (``simulation.theta0``, ``graph.edges[3][0]``):

- an unknown or misspelt key at any level (a section such as ``[desing]``, a
  case variant such as ``Leader``, a key such as ``leader.B``), with a
  ``did you mean '...'`` from :mod:`difflib`;
- a JSON object that gives the same key twice;
- mutually exclusive keys given together (:attr:`Table.exclusive`), naming both;
- a missing required key, or none of a table's alternatives
  (:attr:`Table.one_of`);
- a value of the wrong type, out of its range, or not finite (NaN and inf are
  refused everywhere, node ids included); JSON ``null`` is not a value.

What needs the problem (the length of ``simulation.theta0``, the λ range that
must cover the graph's spectrum, ``robustness.link_failures`` against the
number of links) and the size budgets (:mod:`hinf_tracking.app.budget`) are
checked by :mod:`hinf_tracking.app.spec` after this.

Units: ``1`` is dimensionless; ``s`` seconds; ``steps`` sampling steps;
``state`` the units of the leader's state.
"""

from ._spec_fields import LOCAL_SCHEDULERS, check_value, did_you_mean, join, short
from ..exceptions import SpecError

__all__ = ["Key", "Table", "SCHEMA", "CASE_KEYS", "GRID_ALIASES", "LOCAL_SCHEDULERS",
           "OPTION_SECTIONS", "check_spec", "spec_value", "dotted_keys", "describe"]

class Key:
    """One key of the schema.

    Parameters
    ----------
    kind : str
        ``"bool"``, ``"integer"``, ``"number"``, ``"choice"``, ``"matrix"``
        (a number or a list of equal rows of numbers), ``"vector"`` (a list of
        numbers), ``"edges"``, ``"dt"`` (true or a number), ``"scheduler"``,
        ``"relpath"`` (a relative path), ``"cases"`` (a list of tables of
        :data:`CASE_KEYS`) or ``"grid"`` (one value of a case key, or a list).
    doc : str
        What the key means.
    required : bool, optional
    default : object, optional
        The value used when the key is missing (None: not given).
    low, high : float, optional
        The range of a number, an integer, every entry of a matrix or vector.
    low_open, high_open : bool, optional
        Exclude `low` (`high`) from the range.
    unit : str, optional
        ``"1"`` (dimensionless, the default), ``"s"``, ``"steps"``, ``"state"``.
    choices : tuple of str, optional
        The values of a ``"choice"`` key.
    length : int, optional
        The length of a ``"vector"``.
    case : str, optional
        For a ``"grid"`` key: the case key it sets (``seeds`` sets ``seed``).
    """

    def __init__(self, kind, doc, *, required=False, default=None, low=None, high=None,
                 low_open=False, high_open=False, unit="1", choices=None, length=None,
                 case=None):
        self.kind, self.doc, self.required, self.default = kind, doc, required, default
        self.low, self.high, self.low_open, self.high_open = low, high, low_open, high_open
        self.unit, self.choices, self.length, self.case = unit, choices, length, case


class Table:
    """A section of the schema (or the inline table of one study case).

    Parameters
    ----------
    doc : str
    keys : dict of str to Key
        In the order they are checked.
    required : bool, optional
        The section must be given.
    exclusive : tuple of (tuple of str, tuple of str), optional
        Pairs of key groups that exclude each other: a key of the first group
        and one of the second may not be given together.
    one_of : tuple of tuple of str, optional
        Alternatives, each a tuple of keys that must be given together: at
        least one alternative is required.
    """

    def __init__(self, doc, keys, *, required=False, exclusive=(), one_of=()):
        self.doc, self.keys, self.required = doc, keys, required
        self.exclusive, self.one_of = exclusive, one_of


def _pos(doc, unit="1", default=None, required=False):
    """A positive finite number."""
    return Key("number", doc, low=0.0, low_open=True, unit=unit, default=default,
               required=required)


def _matrix(doc, required=True, low=None):
    return Key("matrix", doc, required=required, low=low)


#: the keys of one ``random_failure_case`` case (``study.cases`` entries and grid axes);
#: the same set as :data:`hinf_tracking.app.study.FAILURE_CASE_KEYS` (a test checks)
CASE_KEYS = {
    "graph": Key("choice", "follower graph family", default="ring",
                 choices=("path", "ring", "complete", "random")),
    "n_followers": Key("integer", "number of followers", required=True, low=1),
    "pin_fraction": Key("number", "fraction of followers pinned to the leader", default=0.2,
                        low=0.0, low_open=True, high=1.0),
    "h": _pos("the paper's h", default=0.2),
    "seed": Key("integer", "seed of the random choices", default=0, low=0),
    "failures": Key("integer", "number of links that fail, chosen at random", default=0,
                    low=0),
    "edge_prob": Key("number", "edge probability of the 'random' family", default=0.3,
                     low=0.0, high=1.0),
    "weight": _pos("follower edge weight", default=1.0),
    "pin": _pos("pinning gain", default=1.0),
}

#: plural spellings of a grid axis in ``[study]`` -> the case key it sets
GRID_ALIASES = {"seeds": "seed", "graphs": "graph", "pin_fractions": "pin_fraction",
                "hs": "h"}


def _study_keys():
    keys = {"cases": Key("cases", "explicit cases: a list of tables of case keys")}
    for name in CASE_KEYS:
        keys[name] = Key("grid", f"grid axis: {CASE_KEYS[name].doc} (a value or a list)",
                         case=name)
        plural = next((p for p, k in GRID_ALIASES.items() if k == name), None)
        if plural:
            keys[plural] = Key("grid", f"grid axis, the plural of '{name}'", case=name)
    keys.update(
        scheduler=Key("scheduler", "'serial', 'threads', 'processes', or a scheduler "
                      "address (only with --allow-remote-scheduler)", default="serial"),
        n_workers=Key("integer", "local cluster size ('threads' or 'processes')", low=1,
                      high=256, unit="workers"),
        out=Key("relpath", "parquet store, relative to --out DIR (and its .csv)",
                default="study.parquet"),
        gain=Key("choice", "'paper': the printed F; 'design': this design's F",
                 default="paper", choices=("paper", "design")))
    return keys


_GRID_EXCLUSIVE = tuple(((case,), (plural,)) for plural, case in GRID_ALIASES.items())

#: section name -> Table; ``""`` holds the top-level keys (``dt``)
SCHEMA = {
    "": Table("top-level keys", {
        "dt": Key("dt", "true (sampling period unspecified) or the sampling period",
                  default=True, low=0.0, low_open=True, unit="s")}),
    "leader": Table("the leader", {
        "A": _matrix("Â, the leader's dynamics, (n*m0) x (n*m0)"),
        "m0": Key("integer", "follower order, the block size of Â", required=True, low=1)},
        required=True),
    "followers": Table("every follower", {
        "A": _matrix("the follower's A, m0 x m0"),
        "B_w": _matrix("the disturbance input, m0 x m_w"),
        "E": _matrix("the sensing matrix, m_y x m0")}, required=True),
    "graph": Table("the communication graph; node 0 is the leader", {
        "h": _pos("the paper's h", required=True),
        "adjacency": _matrix("N x N weights, [i][j] > 0: i receives from j", required=False,
                             low=0.0),
        "nodes": Key("integer", "the number of nodes N, the leader included", low=2,
                     unit="nodes"),
        "edges": Key("edges", "[from, to] or [from, to, weight] rows: 'to' receives from "
                     "'from' (weight > 0, default 1)"),
        "undirected_followers": Key("bool", "mirror every follower-follower edge "
                                    "(default: true unless directed)"),
        "directed": Key("bool", "directed follower links: Theorem 1 does not apply and the "
                        "directed routes run (disk design, stacked network norm)",
                        default=False)},
        required=True,
        exclusive=((("adjacency",), ("nodes", "edges", "undirected_followers")),),
        one_of=(("adjacency",), ("nodes", "edges"))),
    "performance": Table("the performance output", {
        "C": _matrix("the p x (n*m0) output matrix", required=False),
        "C_scale": _pos("C = C_scale * I")},
        required=True, exclusive=((("C",), ("C_scale",)),), one_of=(("C",), ("C_scale",))),
    "design": Table("the Theorem 2 run", {
        "gamma": _pos("its level (omitted: minimised)"),
        "eps": _pos("its ε (omitted: optimised)"),
        "optimise": Key("bool", "also run theorem2-optimal, spectrum and tune",
                        default=True),
        "optimality_time": _pos("seconds to bracket the optimum (branch and bound over F) "
                                "or bound it from below (omitted: not run)")}),
    "simulation": Table("the agent-level runs", {
        "steps": Key("integer", "length of the undisturbed run", default=3000, low=1,
                     unit="steps"),
        "theta0": Key("vector", "the leader's initial state, n*m0 entries (default: ones)",
                      unit="state"),
        "disturbance_steps": Key("integer", "length of the run under the disturbance",
                                 default=600, low=1, unit="steps"),
        "disturbance": Key("choice", "the paper's disturbance, or none", default="paper",
                           choices=("paper", "none"))}),
    "constraints": Table("held by every synthesis", {
        "radius": Key("number", "every mode's spectral radius (per step) < radius",
                      low=0.0, low_open=True, high=1.0),
        "lambda_range": Key("vector", "[a, b]: certify for every D̆ spectrum in it "
                            "(must cover this graph's)", low=-1.0, high=1.0, low_open=True,
                            high_open=True, length=2)}),
    "robustness": Table("link failures of the design's F", {
        "link_failures": Key("integer", "k links failing together", required=True, low=1,
                             unit="links"),
        "budget": Key("integer", "k >= 2: sample at most this many combinations "
                      "(default 2000)", low=1),
        "seed": Key("integer", "seed of that sample", low=0),
        "include_pinning": Key("bool", "pinning links may fail too", default=True)}),
    "study": Table("a parameter study of random_failure_case", _study_keys(),
                   exclusive=((("cases",), tuple(CASE_KEYS) + tuple(GRID_ALIASES)),)
                   + _GRID_EXCLUSIVE,
                   one_of=(("cases",), ("n_followers",))),
}

#: the sections that :class:`hinf_tracking.app.spec.SpecOptions` reads
OPTION_SECTIONS = ("design", "simulation", "constraints", "robustness", "study")


def dotted_keys():
    """Every key of the schema as a dotted name (``"graph.h"``, ``"dt"``), in order.

    Returns
    -------
    list of str
    """
    return [f"{sec}.{k}" if sec else k for sec, table in SCHEMA.items() for k in table.keys]


def spec_value(spec, dotted):
    """The value of `dotted` in a checked `spec`, or the schema's default.

    Parameters
    ----------
    spec : dict
        A spec that passed :func:`check_spec`.
    dotted : str
        ``"section.key"`` or a top-level key.

    Returns
    -------
    object
    """
    section, _, name = dotted.rpartition(".")
    table = spec.get(section, {}) if section else spec
    return table.get(name, SCHEMA[section].keys[name].default)


def _structure(table, value, path, schema_keys):
    """Unknown and repeated keys of one table, then its exclusive pairs."""
    for name in value:
        if not isinstance(name, str) or name not in table.keys:
            raise did_you_mean(path, str(name), table.keys, schema_keys)
    for name in getattr(value, "duplicates", ()):
        raise SpecError(f"spec key {join(path, name)!r} is given twice in one JSON object")
    for first, second in table.exclusive:
        a = [k for k in first if k in value]
        b = [k for k in second if k in value]
        if a and b:
            raise SpecError(f"spec keys {join(path, a[0])!r} and {join(path, b[0])!r} "
                            f"exclude each other: give one of them")


def _required(table, value, path):
    """The required keys of one table, and one of its alternatives."""
    for name, key in table.keys.items():
        if key.required and name not in value:
            raise SpecError(f"spec is missing the required key {join(path, name)!r}"
                            " ('hinf-tracking schema' lists every key)")
    if table.one_of and not any(all(k in value for k in alt) for alt in table.one_of):
        alts = " or ".join(" and ".join(repr(k) for k in alt) for alt in table.one_of)
        raise SpecError(f"spec key {path!r} needs {alts}: "
                        + "; ".join(table.keys[alt[0]].doc for alt in table.one_of))


def check_spec(spec, sections=None):
    """Check `spec` against :data:`SCHEMA` (keys, types, ranges, exclusions).

    Parameters
    ----------
    spec : dict
        As from :func:`hinf_tracking.app.spec.load_spec`.
    sections : iterable of str, optional
        Check only these sections (given or not); the top level is then not
        checked.  Default: the whole spec.

    Raises
    ------
    SpecError
        The first problem found: the structure of every table first (unknown,
        repeated and exclusive keys), then the required keys, then the values.
        The message is one line and names the full dotted key.
    """
    if not isinstance(spec, dict):
        raise SpecError(f"spec must be a table/object, got {type(spec).__name__}")
    names = list(SCHEMA) if sections is None else [s for s in SCHEMA if s in sections]
    all_keys = dotted_keys()
    if sections is None:
        top = Table("", dict(SCHEMA[""].keys, **{s: None for s in SCHEMA if s}))
        _structure(top, spec, "", all_keys)
    tables = [("", spec)] if sections is None else []
    for section in names:
        if not section or section not in spec:
            continue
        value = spec[section]
        if not isinstance(value, dict):
            raise SpecError(f"spec key {section!r} must be a table, got {short(value)}")
        _structure(SCHEMA[section], value, section, all_keys)
        tables.append((section, value))
    if sections is None:
        for section in names:
            if SCHEMA[section].required and section not in spec:
                table = SCHEMA[section]
                first = next((k for k, key in table.keys.items() if key.required), None)
                if first is None:
                    _required(table, {}, section)
                raise SpecError(f"spec is missing the required key '{section}.{first}'"
                                " ('hinf-tracking schema' lists every key)")
    for section, value in tables:
        _required(SCHEMA[section], value, section)
    for section, value in tables:
        for name, key in SCHEMA[section].keys.items():
            if name in value:
                check_value(key, value[name], join(section, name), value, CASE_KEYS)


def _range_text(key):
    lo = "-inf" if key.low is None else f"{key.low:g}"
    hi = "inf" if key.high is None else f"{key.high:g}"
    if key.low is None and key.high is None:
        return ""
    return (f"{'(' if key.low_open or key.low is None else '['}{lo}, {hi}"
            f"{')' if key.high_open or key.high is None else ']'}")


def describe():
    """The schema as a text reference: one line per key.

    Returns
    -------
    str
        ``section.key  type  range  unit  default  meaning`` lines, the
        required keys marked ``(required)``, each section headed by its doc.
    """
    lines = []
    for section, table in SCHEMA.items():
        title = f"[{section}]" if section else "top level"
        lines.append(f"{title}  {table.doc}" + ("  (required)" if table.required else ""))
        for name, key in table.keys.items():
            if key.kind == "grid":              # a case key's value, or a list of them
                key = CASE_KEYS[key.case]
            kind = key.kind if not key.choices else " | ".join(map(repr, key.choices))
            kind += " (or a list)" if table.keys[name].kind == "grid" else ""
            default = "(required)" if key.required else (
                "-" if key.default is None else repr(key.default).replace("True", "true"))
            lines.append(f"  {join(section, name):<30} {kind:<28} {_range_text(key):<14} "
                         f"{key.unit:<12} {default:<16} {table.keys[name].doc}")
        for first, second in table.exclusive:
            lines.append(f"  exclusive: {', '.join(first)} / {', '.join(second)}")
    return "\n".join(lines)
