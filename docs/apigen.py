"""Generate the API reference sources of the Sphinx site from the package itself.

No module or name is listed by hand: the public submodules come from
:func:`pkgutil.iter_modules` over the package (names with a leading
underscore are private and left out), and the package-level names from
``hinf_tracking.__all__``.  What is written here is the task groups of the
index (:data:`GROUPS`, by folder) and the few building blocks kept out of the
sidebar; a module added to ``hinf_tracking/`` appears in its folder's group at
the next build without editing anything here.

``docs/conf.py`` calls :func:`write` before Sphinx reads the sources; the
output directory (``docs/api/``) is generated and not committed.
``tests/test_docs.py`` calls :func:`render` to check that every public name is
in the reference.  Run ``python docs/apigen.py`` to write the files by hand.
"""

import importlib
import inspect
import pkgutil
from pathlib import Path

PACKAGE = "hinf_tracking"
#: where :func:`write` puts the generated pages (relative to ``docs/``)
OUTDIR = Path(__file__).resolve().parent / "api"
#: the automodule options of every module page
MODULE_OPTIONS = (":members:", ":undoc-members:", ":show-inheritance:")

#: The task groups of the API index and of its sidebar, in order: (title, one
#: sentence, the folders and modules, relative to the package, whose pages it
#: holds).  A module belongs to the longest entry that is it or a folder above it.
GROUPS = (
    ("Analyse",
     "Set up a tracking problem (leader, followers, graph) and analyse a given "
     "gain F: stability, the H∞ norm, Theorem 1's mode systems and the network.",
     ("core", "lti", "analysis")),
    ("Design",
     "Find a gain F: Theorem 2's LMIs, the spectrum LMIs, direct tuning of the "
     "exact norm, the lower bound every gain obeys, the decay-rate trade-off.",
     ("synthesis", "tuning")),
    ("Simulate",
     "Run the followers' own estimators and controllers in time, and draw the "
     "paper's figures and the frequency-domain views.",
     ("simulation", "app.plots")),
    ("Large graphs",
     "The network norm of thousands of followers from part of the spectrum of "
     "D̆, and norms known only to lie in a bracket.",
     ("spectral", "analysis.brackets")),
    ("Directed graphs",
     "Follower graphs that break Assumption 1: platoons and digraphs, stability "
     "through the complex modes, the stacked network norm, disk-certified designs "
     "and string stability.",
     ("directed",)),
    ("Robustness",
     "Link failures and switching topologies.",
     ("robust",)),
    ("Studies",
     "Many cases at once, design specs (TOML or JSON) and the hinf-tracking command.",
     ("app",)),
    ("Exceptions",
     "Every error and warning the package raises.",
     ("exceptions",)),
)
#: the group of a module under no entry of :data:`GROUPS`
OTHER = "Other modules"
#: modules that the group's main modules use: on the index, out of the sidebar
BUILDING_BLOCKS = frozenset({
    "synthesis.certificates", "synthesis.gamma_search", "synthesis.lmi",
    "synthesis.lmi_design", "synthesis.scaling", "synthesis.solvers",
    "tuning.quasi_newton", "app.budget", "app.schema",
})


def public_modules(package=PACKAGE):
    """Sorted full names of the package's public submodules and subpackages.

    Every level is walked; a name with a leading ``_`` at any level is private.
    """
    pkg = importlib.import_module(package)
    return sorted(info.name for info in pkgutil.walk_packages(pkg.__path__, prefix=f"{package}.")
                  if not any(part.startswith("_") for part in info.name.split(".")))


def is_subpackage(modname):
    """True for a folder (its page shows the docstring; its modules have their own pages)."""
    return hasattr(importlib.import_module(modname), "__path__")


def _documented_names(module):
    """The names autodoc's ``:members:`` documents for ``module``."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return set(names)


def canonical_name(name, package=PACKAGE):
    """Full dotted name under which ``package.name`` is documented.

    A module is its own page.  Any other object is documented on the page of
    the public submodule that defines it (its ``__module__``) or, for data such
    as constants, of the first public submodule whose ``__all__`` lists the
    same object.  None when no module page documents it; the package page
    then documents it directly.
    """
    pkg = importlib.import_module(package)
    obj = getattr(pkg, name)
    if inspect.ismodule(obj):
        return obj.__name__
    modules = [m for m in public_modules(package) if not is_subpackage(m)]
    owner = getattr(obj, "__module__", None)
    candidates = ([owner] if owner in modules else []) + modules
    for modname in candidates:
        module = importlib.import_module(modname)
        if name in _documented_names(module) and getattr(module, name, None) is obj:
            return f"{modname}.{name}"
    return None


def class_aliases(package=PACKAGE):
    """``{class name: full documented name}`` for numpydoc's type links.

    Every class (exceptions included) in the ``__all__`` of a public module,
    under the module that defines it; a type written ``TrackingProblem`` in a
    docstring then links to its documentation.
    """
    out = {}
    for modname in public_modules(package):
        if is_subpackage(modname):
            continue
        module = importlib.import_module(modname)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if inspect.isclass(obj) and obj.__module__ == modname:
                out.setdefault(name, f"{modname}.{name}")
    return out


def skipped_data(modname):
    """Names of ``modname.__all__`` that ``automodule :members:`` would drop.

    autodoc documents module-level data only when the module's own source
    gives it a ``#:`` doc comment (or docstring); an undocumented constant, or
    one imported from another module, is left out silently even with
    ``:undoc-members:``.  The module page documents these explicitly.
    """
    from sphinx.pycode import ModuleAnalyzer

    module = importlib.import_module(modname)
    try:
        attr_docs = {name for (_, name) in ModuleAnalyzer.for_module(modname).find_attr_docs()}
    except Exception:
        attr_docs = set()
    out = []
    for name in getattr(module, "__all__", ()):
        obj = getattr(module, name, None)
        if (inspect.isclass(obj) or inspect.isroutine(obj) or inspect.ismodule(obj)
                or name in attr_docs):
            continue
        out.append(name)
    return out


def _relative(fullname, package):
    return fullname[len(package) + 1:] if fullname.startswith(package + ".") else fullname


def _title(text, char):
    return f"{text}\n{char * len(text)}\n"


def group_of(modname, package=PACKAGE):
    """The title of the task group whose pages hold module ``modname``.

    The longest entry of :data:`GROUPS` that is ``modname`` or a folder above
    it decides, so a module added to a folder joins the folder's group without
    editing this file; a module under none of them is in :data:`OTHER`.
    """
    short = _relative(modname, package)
    best, title = -1, OTHER
    for group, _, prefixes in GROUPS:
        for prefix in prefixes:
            if (short == prefix or short.startswith(prefix + ".")) and len(prefix) > best:
                best, title = len(prefix), group
    return title


def _prefix_rank(modname, package):
    """Position of the module's folder in its group's entry of :data:`GROUPS`."""
    short = _relative(modname, package)
    for _, _, prefixes in GROUPS:
        for rank, prefix in enumerate(prefixes):
            if short == prefix or short.startswith(prefix + "."):
                return rank
    return len(GROUPS)


def in_sidebar(modname, package=PACKAGE):
    """False for a folder (its modules have their own pages) and for a building block."""
    return not is_subpackage(modname) and _relative(modname, package) not in BUILDING_BLOCKS


def grouped(package=PACKAGE):
    """``[(title, blurb, [names of __all__], [modules])]`` of the index page, in order.

    Names are the package-level names (not the subpackages) under the group of
    the module that documents them; modules are the group's public modules
    that are not folders, sidebar modules first.  Empty groups are left out.
    """
    pkg = importlib.import_module(package)
    blurbs = {title: blurb for title, blurb, _ in GROUPS}
    blurbs.setdefault(OTHER, "Modules of no task group yet.")
    names = {title: [] for title in blurbs}
    modules = {title: [] for title in blurbs}
    for name in pkg.__all__:
        if inspect.ismodule(getattr(pkg, name)):
            continue
        target = canonical_name(name, package)
        owner = target.rsplit(".", 1)[0] if target else package
        names[group_of(owner, package) if target else OTHER].append(name)
    for m in public_modules(package):
        if not is_subpackage(m):
            modules[group_of(m, package)].append(m)
    out = []
    for title in blurbs:
        mods = sorted(modules[title], key=lambda m: (not in_sidebar(m, package),
                                                     _prefix_rank(m, package), m))
        if names[title] or mods:
            out.append((title, blurbs[title], names[title], mods))
    return out


def _autosummary(entries):
    return ["", ".. autosummary::", ""] + [f"   {e}" for e in entries] + [""]


def _group_section(title, blurb, names, mods, package):
    pkg = importlib.import_module(package)
    lines = [_title(title, "-"), blurb]
    linked = [canonical_name(n, package) for n in names]
    if any(linked):
        # relative to the current module (the package), as autosummary wants
        lines += _autosummary(f"~{_relative(t, package)}" for t in linked if t)
    direct = [n for n, t in zip(names, linked) if not t]
    if direct:
        lines += ["", f".. currentmodule:: {package}", ""]
        for name in direct:
            obj = getattr(pkg, name)
            kind = ("autoclass" if inspect.isclass(obj)
                    else "autofunction" if callable(obj) else "autodata")
            lines += [f".. {kind}:: {name}", ""]
    sidebar = [m for m in mods if in_sidebar(m, package)]
    blocks = [m for m in mods if not in_sidebar(m, package)]
    if sidebar:
        lines += ["", ".. rubric:: Modules"] + _autosummary(_relative(m, package) for m in sidebar)
    if blocks:
        lines += ["", ".. rubric:: Building blocks",
                  "", "Used by the modules above; documented, and not in the sidebar."]
        lines += _autosummary(_relative(m, package) for m in blocks)
    if sidebar:
        # the sidebar shows the names without the package prefix
        lines += ["", ".. toctree::", f"   :caption: {title}", "   :hidden:", ""]
        lines += [f"   {_relative(m, package)} <{_relative(m, package)}>" for m in sidebar]
    return lines + [""]


def render(package=PACKAGE):
    """The API reference as ``{file name: reStructuredText}``.

    ``index.rst`` is the package page: the package docstring, then one section
    per task group (:data:`GROUPS`) with a summary table of its names of
    ``__all__`` (each linking to where it is documented), the table of its
    modules and, for the sidebar, a hidden toctree captioned with the group;
    last, the folders.  ``<module>.rst`` is one page per public submodule
    (``automodule`` with every member); the pages of folders and building
    blocks are ``:orphan:`` (out of the sidebar, linked from the index).
    """
    modules = public_modules(package)
    short = {m: _relative(m, package) for m in modules}
    lines = [
        ".. This file is generated by docs/apigen.py at every build; do not edit.",
        "",
        _title("API reference", "="),
        f".. automodule:: {package}",
        "",
        "Grouped by task.  Each group lists the names importable as",
        f"``{package}.<name>`` (documented on the page of the module that defines",
        "them), then its modules; the sidebar holds the modules of every group.",
        "The maths behind the names is on the :doc:`/theory` page.",
        "",
    ]
    for title, blurb, names, mods in grouped(package):
        lines += _group_section(title, blurb, names, mods, package)
    folders = [m for m in modules if is_subpackage(m)]
    lines += [
        _title("Package layout", "-"),
        "The folders of the package, as in the README's layout; each page shows",
        "the folder's docstring and links to its modules.  Private modules (a",
        "leading underscore) are not documented.",
    ]
    lines += _autosummary(short[m] for m in folders)
    pages = {"index.rst": "\n".join(lines) + "\n"}

    for m in modules:
        body = [
            ".. This file is generated by docs/apigen.py at every build; do not edit.",
            "",
        ]
        if not in_sidebar(m, package):
            body += [":orphan:", ""]
        body += [
            _title(f"``{m}``", "="),
            f".. automodule:: {m}",
        ]
        if is_subpackage(m):
            # the folder's docstring, and links to its modules (documented on their own pages)
            body += ["", ".. autosummary::", ""]
            # relative to the folder, the current module (as autosummary wants)
            body += [f"   {c.rsplit('.', 1)[1]}" for c in modules
                     if c.rsplit(".", 1)[0] == m]
        else:
            body += [f"   {opt}" for opt in MODULE_OPTIONS]
            for name in skipped_data(m):
                body += ["", f".. autodata:: {m}.{name}"]
        pages[f"{short[m]}.rst"] = "\n".join(body) + "\n"
    return pages


def write(outdir=OUTDIR, package=PACKAGE):
    """Write :func:`render`'s pages to ``outdir``, only the ones that changed.

    Pages of modules that no longer exist are removed, so Sphinx neither keeps
    them nor warns about them.
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    pages = render(package)
    for stale in outdir.glob("*.rst"):
        if stale.name not in pages:
            stale.unlink()
    for fname, text in pages.items():
        path = outdir / fname
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
    return sorted(pages)


if __name__ == "__main__":
    for fname in write():
        print(OUTDIR / fname)
