"""The package's layout rules, checked on its source.

- **No import cycles**, function-level imports included (an ``__init__`` that
  re-exports its children is not a cycle of concepts; the same rule as
  ``../shared/tools/structure.py``).
- **No private name used across modules**: ``from x import _name`` inside the
  package is refused (a private *module* may be imported by its neighbours; its
  names are then its internal API, named without an underscore).
- **The 0.1 flat paths are aliases**: ``hinf_tracking.topology`` and
  ``ht.topology`` are the very module object ``hinf_tracking.core.topology``.
"""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import hinf_tracking as ht
from hinf_tracking import _aliases

PACKAGE_DIR = Path(ht.__file__).resolve().parent
PKG = "hinf_tracking"


def _modules():
    """{dotted name: (path, is_package)} of every module of the package."""
    out = {}
    for path in PACKAGE_DIR.rglob("*.py"):
        parts = (PKG,) + path.relative_to(PACKAGE_DIR).with_suffix("").parts
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


MODULES = _modules()


def _imports(name):
    """``(module imported, names imported)`` pairs of one module's source."""
    path, is_pkg = MODULES[name]
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parent = base[:len(base) - node.level + 1]
                mod = ".".join(parent + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            yield mod, tuple(a.name for a in node.names)


def _graph():
    graph = {}
    for name, (_, is_pkg) in MODULES.items():
        edges = set()
        if not is_pkg:
            for mod, names in _imports(name):
                edges |= {m for m in [mod] + [f"{mod}.{n}" for n in names] if m in MODULES}
        graph[name] = edges - {name}
    return graph


def _cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, comps = {}, {}, [], set(), []

    def strong(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in graph:
        if v not in index:
            strong(v)
    return comps


def test_no_import_cycles():
    graph = _graph()
    assert graph["hinf_tracking.core.problem"], "the import graph was not read"
    assert _cycles(graph) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_private_name_is_imported_across_modules():
    reach_ins = []
    for name in MODULES:
        for mod, names in _imports(name):
            if not mod.startswith(PKG):
                continue
            for n in names:
                if n.startswith("_") and f"{mod}.{n}" not in MODULES:
                    reach_ins.append(f"{name}: from {mod} import {n}")
    assert reach_ins == []


@pytest.mark.parametrize("old, new", sorted(_aliases.ALIASES.items()))
def test_each_flat_path_is_the_new_module(old, new):
    module = importlib.import_module(f"{PKG}.{new}")
    assert importlib.import_module(f"{PKG}.{old}") is module
    assert getattr(ht, old) is module
    assert module.__name__ == f"{PKG}.{new}"


def test_old_from_imports_and_folder_reexports():
    from hinf_tracking.simulation import simulate
    from hinf_tracking.synthesis import synthesize
    from hinf_tracking.topology import kappa0
    from hinf_tracking.tuning import observer_start, tune

    assert synthesize is ht.synthesize and tune is ht.tune and simulate is ht.simulate
    assert kappa0 is ht.core.topology.kappa0 and callable(observer_start)
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        ht.nonexistent  # noqa: B018


def test_every_folder_reexports_what_its_modules_export():
    for name, (_, is_pkg) in MODULES.items():
        if not is_pkg or name in (PKG, f"{PKG}.app"):
            continue
        folder = importlib.import_module(name)
        for child in folder._MODULES:
            for attr in child.__all__:
                assert getattr(folder, attr) is getattr(child, attr), (name, attr)


def test_import_loads_neither_the_cli_nor_pyplot():
    code = ("import sys, hinf_tracking as ht; "
            "bad = [m for m in ('hinf_tracking.app.cli', 'hinf_tracking.app.plots', "
            "'matplotlib.pyplot', 'dask', 'pandas') if m in sys.modules]; "
            "assert not bad, bad; ht.plots; "
            "assert 'hinf_tracking.app.plots' in sys.modules; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_an_alias_keeps_the_module_s_own_spec_and_reloads():
    code = """
import importlib, inspect, subprocess, sys, warnings
warnings.simplefilter("error")          # an ImportWarning from a wrong __spec__ fails
import hinf_tracking as ht
inspect.getmembers(ht)                  # touches every alias
import hinf_tracking.norms as old
assert old.__spec__.name == old.__name__ == "hinf_tracking.lti.norms"
old.hinfnorm = None
importlib.reload(old)                   # re-runs the real module under its own name
assert callable(ht.lti.norms.hinfnorm) and old.__name__ == "hinf_tracking.lti.norms"
assert ht.core.topology.__spec__.name == "hinf_tracking.core.topology"
# lazy relative imports (a loose bisection imports the same modules as the default one)
ht.tuning.tradeoffs.tradeoff(ht.paper_example(), [0.999], tune=False, rtol=2e-2,
                             warm_start=False)
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_python_dash_m_runs_an_old_path():
    out = subprocess.run([sys.executable, "-m", "hinf_tracking.cli", "--help"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.startswith("usage: hinf-tracking"), out.stderr
