"""The hinf-tracking command: example, design SPEC, and broken specs."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from hinf_tracking import cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RING = os.path.join(ROOT, "examples", "ring6.toml")


def test_example_writes_figures_and_numbers(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["example", "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    for word in ("kappa", "eigenvalues of D_breve", "lambda0", "LMI status",
                 "paper's printed F", "network (direct)", "sqrt(sum|e|^2"):
        assert word in text
    for name in ("fig2_theta1.png", "fig3_theta2.png", "fig4_theta3.png",
                 "fig5_tracking_error.png", "fig6_energy.png", "mode_sigmas.png",
                 "results.json", "mode_norms.csv"):
        assert (out / name).stat().st_size > 0
    res = json.loads((out / "results.json").read_text())
    assert res["theorem2"]["achieved_gamma"] < res["theorem2"]["gamma"]
    sim = res["simulation"]
    assert sim["sqrt_energy_ratio"] <= sim["achieved_gamma"]
    # the table's κ is what the problem says
    assert res["kappa"] == pytest.approx(3.6)


def test_design_spec_roundtrip_toml_and_json(tmp_path):
    out = tmp_path / "ring"
    assert cli.main(["design", RING, "--out", str(out), "--quiet", "--no-figures",
                     "--no-optimise"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert len(res["eigenvalues"]) == 6
    # the same spec as JSON
    import tomllib
    spec = tomllib.loads(open(RING).read())
    jpath = tmp_path / "ring.json"
    jpath.write_text(json.dumps(spec))
    out2 = tmp_path / "ring_json"
    assert cli.main(["design", str(jpath), "--out", str(out2), "--quiet", "--no-figures",
                     "--no-optimise"]) == 0
    res2 = json.loads((out2 / "results.json").read_text())
    np.testing.assert_allclose(res2["eigenvalues"], res["eigenvalues"])


def _spec_with(tmp_path, edit):
    import tomllib
    spec = tomllib.loads(open(RING).read())
    edit(spec)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(spec))
    return path


@pytest.mark.parametrize("edit, key", [
    (lambda s: s["leader"].pop("A"), "leader.A"),
    (lambda s: s["followers"].__setitem__("E", [[1.0, 2.0]]), "followers.E"),
    (lambda s: s["followers"].__setitem__("B_w", [["x"]]), "followers.B_w"),
    (lambda s: s["graph"].__setitem__("edges", [[0, 1, 1.0], [2, 3, 1.0]]), "graph"),
    (lambda s: s["graph"].__setitem__("h", -1), "graph.h"),
    (lambda s: s["simulation"].__setitem__("theta0", [1.0]), "simulation.theta0"),
    (lambda s: s.pop("performance"), "performance"),
])
def test_broken_spec_exit_2_no_traceback_nothing_written(tmp_path, edit, key):
    path = _spec_with(tmp_path, edit)
    out = tmp_path / "never"
    proc = subprocess.run([sys.executable, "-m", "hinf_tracking", "design", str(path),
                           "--out", str(out)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert key in proc.stderr
    assert proc.stderr.strip().count("\n") == 0          # one paragraph
    assert not out.exists()


def test_spanning_tree_failure_names_followers(tmp_path):
    path = _spec_with(tmp_path, lambda s: s["graph"].__setitem__(
        "edges", [[0, 1, 1.0], [1, 2, 1.0], [3, 4, 1.0], [4, 5, 1.0], [5, 6, 1.0]]))
    proc = subprocess.run([sys.executable, "-m", "hinf_tracking", "design", str(path),
                           "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert proc.returncode == 2 and "3, 4, 5, 6" in proc.stderr


def test_missing_file_and_bad_syntax(tmp_path):
    assert cli.main(["design", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o")]) == 2
    bad = tmp_path / "bad.toml"
    bad.write_text("[leader\nA = 1")
    assert cli.main(["design", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_help_is_complete():
    proc = subprocess.run([sys.executable, "-m", "hinf_tracking", "--help"],
                          capture_output=True, text=True)
    assert proc.returncode == 0 and "example" in proc.stdout and "design" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "hinf_tracking", "design", "--help"],
                          capture_output=True, text=True)
    assert "--out" in proc.stdout and "spec" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "hinf_tracking"], capture_output=True,
                          text=True)
    assert proc.returncode != 0


def test_out_is_a_file(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert cli.main(["example", "--out", str(target), "--quiet", "--no-optimise",
                     "--no-figures"]) == 2
    assert "cannot write" in capsys.readouterr().err
