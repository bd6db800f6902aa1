"""The benchmark script runs (quick sizes) and its results are self-consistent.

Not timed: the assertions are about what the numbers mean (the two norm
routes agree, timings are finite and positive) and about the README block the
script writes (it renders every row and parses back to the same numbers).
"""

import math
import os
import re
import shutil
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))


@pytest.fixture(scope="module")
def quick():
    import run

    return run, run.main(["--quick"])


def _positive_finite(x):
    return isinstance(x, (int, float, np.floating)) and math.isfinite(x) and x > 0


def test_the_two_norm_routes_agree(quick):
    _, res = quick
    rows = res["modes_vs_direct"]
    assert [r["followers"] for r in rows] == [10, 20]
    for r in rows:
        assert np.isfinite(r["norm_modes"]) and np.isfinite(r["norm_linfnorm"])
        assert r["norm_modes"] == pytest.approx(r["norm_linfnorm"], rel=1e-6)
        # the reported gap is the gap of the two reported norms
        assert r["rel_gap"] == pytest.approx(
            abs(r["norm_modes"] - r["norm_linfnorm"]) / r["norm_linfnorm"], abs=1e-15)


def test_timings_are_positive_and_finite(quick):
    # (a ratio is only ever rendered from its two timings, see render_markdown;
    # asserting that quotient again here could not fail)
    _, res = quick
    for r in res["modes_vs_direct"]:
        assert _positive_finite(r["modes_s"]) and _positive_finite(r["linfnorm_s"])
    c = res["components"]
    assert _positive_finite(c["split_s"]) and _positive_finite(c["dense_s"])
    assert c["components"] == 10
    m = res["simulation"]
    for key in ("full_s", "summary_s", "naive_ms_per_step", "vector_ms_per_step"):
        assert _positive_finite(m[key]), key
    for r in res["large"]:
        parts = r["build_s"] + r["eig_s"] + r["norms_s"]
        assert _positive_finite(r["total_s"]) and parts <= r["total_s"] * (1 + 1e-9)
        assert r["per_mode_ms"] == pytest.approx(1e3 * r["norms_s"] / r["unique_modes"])
        assert 1 <= r["unique_modes"] <= r["followers"]


def test_synthesis_rows_are_certified(quick):
    _, res = quick
    rows = res["synthesis"]
    assert rows[0]["method"] == "paper's printed F" and rows[0]["certified"] is None
    for r in rows[1:]:
        assert _positive_finite(r["seconds"])
        # what is certified bounds what is achieved (the exact network norm)
        assert r["achieved"] <= r["certified"] * (1 + 1e-9), r["method"]
    fixed = next(r for r in rows if r["method"] == "theorem2, gamma=1, eps=0.25")
    assert fixed["certified"] == 1.0
    big = res["synthesis_large"]
    assert big["followers"] == 1000 and big["achieved"] <= big["certified"] * (1 + 1e-9)


def _table(block, heading):
    """The data rows (lists of cell strings) of the table after `heading`."""
    part = block.split(heading, 1)[1]
    rows = []
    for line in part.splitlines()[1:]:
        if not line.strip():
            if rows:
                break
            continue
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows.append(cells)
    return rows[2:]          # header and alignment rows


def _number(cell):
    return float(re.match(r"[-+0-9.,e]+", cell.replace(",", "")).group(0))


def test_written_readme_block_parses_back(quick, tmp_path):
    run, res = quick
    path = tmp_path / "README.md"
    shutil.copy(os.path.join(ROOT, "benchmarks", "README.md"), path)
    before = path.read_text()
    run.write_readme(res, path=str(path))
    text = path.read_text()
    # only the block between the markers changed
    head, rest = before.split(run.START, 1)
    _, tail = rest.split(run.END, 1)
    assert text.startswith(head + run.START) and text.endswith(run.END + tail)
    block = text.split(run.START, 1)[1].split(run.END, 1)[0]
    assert block.strip() == run.render_markdown(res).strip()
    assert f"**Run of {res['date']}**" in block and res["machine"] in block
    for k in range(1, 8):
        assert re.search(rf"^### {k}\. ", block, flags=re.M), k
    # section 1: one row per size, the numbers are the results'
    rows = _table(block, "### 1.")
    assert len(rows) == len(res["modes_vs_direct"])
    for cells, r in zip(rows, res["modes_vs_direct"]):
        assert int(cells[0]) == r["followers"]
        assert _number(cells[1]) == pytest.approx(r["modes_s"] * 1e3, abs=0.006)
        assert _number(cells[4]) == pytest.approx(r["rel_gap"], rel=0.06, abs=1e-300)
    # section 2 and 4: one row per entry
    assert len(_table(block, "### 2.")) == len(res["large"])
    syn = _table(block, "### 4.")
    assert [c[0] for c in syn] == [r["method"] for r in res["synthesis"]]
    for cells, r in zip(syn, res["synthesis"]):
        assert _number(cells[2]) == pytest.approx(r["achieved"], abs=6e-5)
    # section 7: the headline ratio
    ratio = re.search(r"\*\*(\d+)×\*\* per step", block)
    assert ratio and int(ratio.group(1)) == round(res["simulation"]["ratio"])


def test_from_json_renders_the_same_block(quick, tmp_path, capsys):
    import json

    run, res = quick
    path = tmp_path / "out.json"
    path.write_text(json.dumps(res, default=float))
    again = run.main(["--from-json", str(path)])
    assert run.render_markdown(again) == run.render_markdown(res)
    assert run.render_markdown(res) in capsys.readouterr().out
