"""The classroom notebooks, as committed: clean, typeset, with exercises.

Fast: nothing is executed here.  Running every cell, the exercises and their
hidden answers included, is nbmake's job (``make test`` collects
``notebooks/`` with ``--nbmake``, checked below) and myst-nb's in ``make docs``.
This file checks what a run cannot see:

* no outputs or execution counts are committed (the docs build executes the
  notebooks; committed outputs would go stale and bloat the diffs);
* figures are SVG (the first code cell sets the inline backend);
* every notebook ends with a "Try it" exercise: a task with what to expect, a
  code cell the student edits (untagged, so it runs as committed) and a hidden
  answer cell (tag ``hide-input`` or ``hide-cell``, honoured by myst-nb) that
  checks the expectation with an ``assert``;
* markdown cells typeset their maths: no Greek letters, combining accents
  (D̆, C̃), Unicode sub/superscripts or maths symbols, and no ASCII ``z_i^1``,
  ``r^k`` outside ``$...$``/``$$...$$`` (code spans and link targets excepted);
* every link to the "Problem and theorems" page goes to an anchor that page
  defines, by the absolute path ``/theory.md`` (``docs/notebooks`` is a
  symbolic link to ``notebooks/``, through which relative paths do not
  resolve), and a link written as an equation number, ``[(9)](...)``, shows
  the number that page gives that equation.
"""

import configparser
import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
THEORY = ROOT / "docs" / "theory.md"
HIDDEN = {"hide-input", "hide-cell"}

# maths written without $...$
MATH_BLOCK = re.compile(r"\$\$.+?\$\$", re.S)
MATH_INLINE = re.compile(r"(?<![\\$])\$(?!\$)[^$\n]+?(?<!\\)\$")
CODE = re.compile(r"```.*?```|`[^`\n]*`", re.S)
LINK_TARGET = re.compile(r"\]\([^)\s]*\)")
RAW_MATH = [
    (re.compile(r"[\u0370-\u03ff\u1f00-\u1fff]"), "a Greek letter"),
    (re.compile(r"[A-Za-z][\u0300-\u036f]"), "a letter with a combining accent (D̆, C̃)"),
    (re.compile(r"[\u2070-\u209f\u00b2\u00b3\u00b9]"), "a Unicode sub- or superscript"),
    (re.compile(r"[‖≤≥≈≠≻≺⪰⪯∞⊗√−∑∈∀→⟂]"), "a maths symbol"),
    (re.compile(r"\b[A-Za-z]+_[A-Za-z0-9{]"), "an ASCII subscript such as z_i"),
    (re.compile(r"[A-Za-z0-9)\]}]\^[A-Za-z0-9{(\-]"), "an ASCII superscript such as r^k"),
]
THEORY_LINK = re.compile(r"\[([^\]]*)\]\(([^)\s]*theory\.md)(?:#([^)\s]*))?\)")


def _id(path):
    return path.stem


@pytest.fixture(scope="module", params=NOTEBOOKS, ids=_id)
def nb(request):
    return nbformat.read(request.param, as_version=4)


def _markdown(nb):
    return [c for c in nb.cells if c.cell_type == "markdown"]


def _tags(cell):
    return set(cell.get("metadata", {}).get("tags", []))


def test_the_five_notebooks_are_there():
    assert [p.name for p in NOTEBOOKS] == [
        "01_paper_example.ipynb", "02_modes_vs_network.ipynb",
        "03_topology_and_design.ipynb", "04_robust_design.ipynb", "05_platoon.ipynb"]


def test_valid_and_committed_without_outputs(nb):
    nbformat.validate(nb)
    assert nb.nbformat == 4
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"
             and (c.get("outputs") or c.get("execution_count") is not None)]
    assert not dirty, f"cells {dirty} have outputs or execution counts: clear them before committing"


def test_ends_with_an_exercise_and_a_hidden_answer(nb):
    heads = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "markdown" and re.match(r"#+ Try it\b", c.source)]
    assert heads, "no '## Try it' exercise"
    first = heads[0]
    task = nb.cells[first].source
    assert "**Task.**" in task and "**What to expect.**" in task
    after = nb.cells[first:]
    code = [c for c in after if c.cell_type == "code"]
    student = [c for c in code if not _tags(c) & HIDDEN]
    answers = [c for c in code if _tags(c) & HIDDEN]
    assert student, "no code cell for the student to edit (untagged)"
    assert answers, "no hidden answer cell (tag 'hide-input' or 'hide-cell')"
    assert all("assert" in c.source for c in answers), "an answer cell checks nothing"
    assert "edit me" in student[0].source
    assert nb.cells.index(student[0]) < nb.cells.index(answers[0])


def _prose(text):
    """The text of a markdown cell without its maths, code spans and link targets."""
    for pattern in (MATH_BLOCK, CODE, MATH_INLINE, LINK_TARGET):
        text = pattern.sub(" ", text)
    return text


def test_prose_helper_strips_maths_code_and_links():
    text = r"a $\lambda_i$ b $$z_i^1$$ `r^k` [(9)](/theory.md#eq-estimator) c"
    assert _prose(text).split() == ["a", "b", "[(9)", "c"]
    for raw in ("λ_i", "z_i^1", "r^k", "D̆", "‖e‖₂", "x ≤ 1"):
        assert any(p.search(_prose(raw)) for p, _ in RAW_MATH), raw


def test_maths_is_typeset(nb):
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown":
            continue
        prose = _prose(cell.source)
        for pattern, what in RAW_MATH:
            for m in pattern.finditer(prose):
                context = prose[max(0, m.start() - 25):m.end() + 25].replace("\n", " ")
                problems.append(f"cell {i}: {what} outside $...$: ...{context}...")
    assert not problems, "\n".join(problems)


def _anchors_and_tags():
    """{anchor: the \\tag{...} of the equation it labels, or None} of docs/theory.md."""
    text = THEORY.read_text(encoding="utf-8")
    labels = list(re.finditer(r"^\(([A-Za-z0-9_-]+)\)=\s*$", text, flags=re.M))
    out = {}
    for k, m in enumerate(labels):
        end = labels[k + 1].start() if k + 1 < len(labels) else len(text)
        tag = re.search(r"\\tag\{([^}]*)\}", text[m.end():end])
        out[m.group(1)] = tag.group(1) if tag else None
    return out


def test_links_to_the_theory_page_resolve(nb):
    if not THEORY.exists():
        pytest.skip("docs/theory.md is not there yet")
    anchors = _anchors_and_tags()
    links = [m for c in _markdown(nb) for m in THEORY_LINK.finditer(c.source)]
    assert links, "the notebook never links to the Problem and theorems page"
    for text, path, anchor in (m.groups() for m in links):
        assert path == "/theory.md", (
            f"[{text}]({path}): write /theory.md (docs/notebooks is a symbolic link, "
            f"relative paths do not resolve through it)")
        if anchor is None:
            continue
        assert anchor in anchors, f"[{text}]: docs/theory.md has no anchor ({anchor})="
        number = re.fullmatch(r"\((\d+)\)", text)
        if number:
            assert anchors[anchor] == number.group(1), (
                f"[{text}](#{anchor}): docs/theory.md numbers that equation "
                f"({anchors[anchor]})")


def test_make_test_runs_every_notebook_cell():
    """The exercise and answer cells run in ``make test``: nbmake collects notebooks/."""
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    opts = cfg["tool:pytest"]
    assert "notebooks" in opts["testpaths"].split()
    assert "--nbmake" in opts["addopts"].split()


def test_figures_are_vector_graphics(nb):
    """Crisp figures on the site and in Jupyter: the first code cell asks for SVG."""
    first = next(c for c in nb.cells if c.cell_type == "code")
    assert re.search(r'^%config InlineBackend\.figure_formats = \["svg"\]', first.source, re.M)
