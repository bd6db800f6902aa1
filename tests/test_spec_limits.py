"""Sizes refused before allocation, the output directory checked first, scheduler
addresses opt-in: every break of "Sizes are not checked before allocation" and
"Scheduler addresses" (issue 21) as a regression test through the CLI in this process."""

import json
import os
import time
import tracemalloc

import pytest

from hinf_tracking.app import cli
from hinf_tracking.app.budget import (Limits, dense_route_bytes, format_size, nesting_depth,
                                      parse_size)
from hinf_tracking.app.spec import load_spec, problem_from_spec
from hinf_tracking.exceptions import BudgetError, SpecError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RING = os.path.join(ROOT, "examples", "ring6.toml")
FAST = ["--no-figures", "--no-optimise"]


def _write(tmp_path, data, name="spec.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data), encoding="utf-8")
    return path


def _main(tmp_path, capsys, data, extra=(), quiet=False):
    """``cli.main(["design", ...])`` of `data` (a dict or a text): status, stderr, out."""
    path = _write(tmp_path, data, "spec.toml" if isinstance(data, str) else "spec.json")
    out = tmp_path / "out"
    status = cli.main(["design", str(path), "--out", str(out), *FAST,
                       *(["--quiet"] if quiet else []), *extra])
    return status, capsys.readouterr().err, out


def _refused(status, err, *words):
    """Exit 2, one line with `words`, no traceback, and no stage was started."""
    assert status == 2, err
    assert "Traceback" not in err and err.strip().count("\n") == 0, err
    assert "[1/" not in err, "a stage ran before the refusal"
    for word in words:
        assert word in err, (word, err)


def _ring(**sections):
    data = load_spec(RING)
    for key, value in sections.items():
        data[key] = value
    return data


def _path_graph(nodes):
    data = _ring()
    data["graph"] = {"h": 0.2, "nodes": nodes,
                     "edges": [[0, 1]] + [[i, i + 1] for i in range(1, nodes - 1)]}
    return data


# -- the dense route ---------------------------------------------------------------
@pytest.mark.parametrize("nodes, size", [(10 ** 9, "EiB"), (15000, "GiB")])
def test_dense_route_refused_before_allocation(tmp_path, capsys, nodes, size):
    data = _ring()
    data["graph"]["nodes"] = nodes
    if nodes < 10 ** 6:
        data = _path_graph(nodes)
    tracemalloc.start()
    status, err, out = _main(tmp_path, capsys, data)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    _refused(status, err, f"'graph.nodes' = {nodes}", size, "--max-memory", "4.0 GiB")
    # refused before allocation: the traced peak, not a wall-clock time (a shared
    # machine made a 3 s limit fail once)
    assert peak < 100 * 2 ** 20, format_size(peak)
    assert not out.exists()


def test_max_memory_flag_lowers_and_raises_the_limit(tmp_path, capsys):
    status, err, _ = _main(tmp_path, capsys, _ring(), ["--max-memory", "1K"])
    _refused(status, err, "'graph.nodes' = 7", "--max-memory 2KiB")
    assert dense_route_bytes(7) > 1024
    with pytest.raises(SystemExit) as exc:
        cli.main(["design", RING, "--max-memory", "lots"])
    assert exc.value.code == 2 and "not a memory size" in capsys.readouterr().err
    assert parse_size("4GiB") == parse_size("4G") == 4 * 2 ** 30
    data = _path_graph(300)
    data["simulation"] = {"steps": 1, "disturbance_steps": 1}
    with pytest.raises(BudgetError, match="'graph.nodes' = 300"):
        problem_from_spec(data, Limits(max_memory=dense_route_bytes(300) - 1))
    problem, _ = problem_from_spec(data, Limits(max_memory=dense_route_bytes(300)))
    assert problem.n_followers == 299


def test_adjacency_rows_count_as_nodes():
    data = _ring()
    data["graph"] = {"h": 0.2, "adjacency": [[0, 0], [1, 0]]}
    with pytest.raises(BudgetError, match="'graph.adjacency' = 2 nodes"):
        problem_from_spec(data, Limits(max_memory=64))


# -- the simulations ---------------------------------------------------------------
def test_steps_refused_before_the_design_runs(tmp_path, capsys, monkeypatch):
    import hinf_tracking.synthesis.methods as methods

    monkeypatch.setattr(methods, "synthesize", lambda *a, **k: pytest.fail("design ran"))
    data = _ring()
    data["simulation"]["steps"] = 10 ** 12
    status, err, out = _main(tmp_path, capsys, data)
    _refused(status, err, "simulation.steps = 1000000000000", "TiB", "--max-memory")
    assert not out.exists()


def test_run_pipeline_refuses_steps_itself(tmp_path, monkeypatch):
    import hinf_tracking as ht
    import hinf_tracking.synthesis.methods as methods

    monkeypatch.setattr(methods, "synthesize", lambda *a, **k: pytest.fail("design ran"))
    with pytest.raises(BudgetError, match="steps = 1000000000000.*max_memory="):
        cli.run_pipeline(ht.paper_example(), tmp_path / "o", steps=10 ** 12, quiet=True)
    with pytest.raises(BudgetError, match="disturbance_steps = 5000"):
        cli.run_pipeline(ht.paper_example(), tmp_path / "o", disturbance_steps=5000,
                         quiet=True, max_memory=10 ** 5)
    assert not (tmp_path / "o").exists()


# -- the study cases and the link failures -----------------------------------------
def test_a_small_spec_expanding_to_a_million_cases_is_refused(tmp_path, capsys):
    study = {"n_followers": list(range(1, 101)), "seeds": list(range(100)),
             "failures": list(range(100))}
    path = _write(tmp_path, _ring(study=study))
    assert path.stat().st_size < 10_000
    t0 = time.perf_counter()
    status, err, _ = _main(tmp_path, capsys, _ring(study=study))
    _refused(status, err, "1,000,000 cases", "above the limit of 10,000",
             "--max-cases 1000000")
    assert time.perf_counter() - t0 < 3


def test_max_cases_is_the_limit():
    data = _ring(study={"n_followers": [4, 6], "seeds": [0, 1]})
    with pytest.raises(BudgetError, match="4 cases, above the limit of 3"):
        problem_from_spec(data, Limits(max_cases=3))
    _, opts = problem_from_spec(data, Limits(max_cases=4))
    assert len(opts.study["cases"]) == 4
    data = _ring(study={"cases": [{"n_followers": 4, "seed": s} for s in range(5)]})
    with pytest.raises(BudgetError, match="'study.cases' is 5 cases"):
        problem_from_spec(data, Limits(max_cases=4))


def test_max_cases_flag(tmp_path, capsys):
    data = _ring(study={"n_followers": [4, 6], "seeds": [0, 1]})
    status, err, _ = _main(tmp_path, capsys, data, ["--max-cases", "3"])
    _refused(status, err, "--max-cases 4")


def test_a_study_case_too_large_for_memory_is_refused():
    with pytest.raises(BudgetError, match="n_followers = 1000000.*--max-memory"):
        problem_from_spec(_ring(study={"n_followers": [4, 10 ** 6]}))


def test_link_failures_are_counted(tmp_path, capsys):
    data = _ring(robustness={"link_failures": 2})
    status, err, _ = _main(tmp_path, capsys, data, ["--max-cases", "5"])
    _refused(status, err, "link_failures = 2 on 8 links", "28 cases", "--max-cases 28")
    data = _ring(robustness={"link_failures": 3, "budget": 10 ** 9})
    _, opts = problem_from_spec(data)          # C(8, 3) = 56 are evaluated
    assert opts.robustness["budget"] == 10 ** 9


# -- the nesting depth -------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_deep_nesting_is_a_spec_error(tmp_path, capsys, suffix):
    n = 200_000
    text = ("a = " + "[" * n + "]" * n) if suffix == ".toml" else \
        '{"a": ' + "[" * n + "]" * n + "}"
    path = _write(tmp_path, text, "deep" + suffix)
    status = cli.main(["design", str(path), "--out", str(tmp_path / "o")])
    _refused(status, capsys.readouterr().err, "nests brackets 200001" if suffix == ".json"
             else "nests brackets 200000", "--max-depth")


def test_nesting_hidden_from_the_quick_scan_is_still_refused(tmp_path, capsys):
    text = '{"x": "' + "]" * 50_000 + '", "a": ' + "[" * 20_000 + "]" * 20_000 + "}"
    assert nesting_depth(text, toml=False) <= 32       # the strings fooled the scan
    path = _write(tmp_path, text, "deep.json")
    status = cli.main(["design", str(path), "--out", str(tmp_path / "o")])
    _refused(status, capsys.readouterr().err, "too deep to parse")


def test_max_depth_flag(tmp_path, capsys):
    data = _ring()
    data["deep"] = json.loads("[" * 40 + "]" * 40)
    status, err, _ = _main(tmp_path, capsys, data)
    _refused(status, err, "41 deep", "--max-depth 41")
    status, err, _ = _main(tmp_path, capsys, data, ["--max-depth", "64"])
    _refused(status, err, "'deep' is unknown")
    text = 'a = "' + "[" * 40 + '" # ' + "{" * 40 + "\n[b]\nc = [[1]]"
    assert nesting_depth(text) == 2           # strings and comments aside


# -- the output directory ----------------------------------------------------------
def test_an_output_file_that_cannot_be_written_is_found_first(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "results.json").mkdir(parents=True)
    path = _write(tmp_path, _ring())
    status = cli.main(["design", str(path), "--out", str(out), *FAST])
    err = capsys.readouterr().err
    _refused(status, err, "cannot write the results", "results.json exists")


def test_a_directory_refusing_writes_is_found_first(tmp_path, capsys, monkeypatch):
    """As root, file modes do not bind: the refusal is simulated at the probe."""
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    path = _write(tmp_path, _ring())
    status = cli.main(["design", str(path), "--out", str(tmp_path / "out"), *FAST])
    _refused(status, capsys.readouterr().err, "cannot write the results", "Permission denied")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="needs a user whom file modes bind (not root)")
def test_an_unwritable_output_directory_is_found_first(tmp_path, capsys):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o500)
    try:
        path = _write(tmp_path, _ring())
        status = cli.main(["design", str(path), "--out", str(out), *FAST])
        _refused(status, capsys.readouterr().err, "cannot write the results")
    finally:
        out.chmod(0o700)


@pytest.mark.parametrize("name", ["results.json", "Results.JSON", "mode_norms.parquet",
                                  "fig2_theta1.png", "results.json/s.parquet",
                                  "link_failures.csv", "./mode_norms.csv"])
def test_study_out_colliding_with_an_output_is_refused_first(tmp_path, capsys, name):
    data = _ring(study={"n_followers": [4], "out": name})
    status, err, out = _main(tmp_path, capsys, data)
    _refused(status, err, "would overwrite the pipeline's own output", "'study.out'")
    assert not out.exists()


# -- scheduler addresses -----------------------------------------------------------
@pytest.mark.parametrize("address", ["tcp://203.0.113.5:8786", "203.0.113.5:8786",
                                     "tls://scheduler.example:8786"])
def test_a_scheduler_address_needs_the_flag(tmp_path, capsys, address):
    data = _ring(study={"n_followers": [4], "scheduler": address})
    status, err, _ = _main(tmp_path, capsys, data)
    _refused(status, err, "'study.scheduler'", "remote scheduler address", "unpickles",
             "--allow-remote-scheduler")
    _, opts = problem_from_spec(data, allow_remote_scheduler=True)
    assert opts.study["scheduler"] == address


@pytest.mark.parametrize("scheduler", ["serial", "threads", "processes"])
def test_local_schedulers_need_no_flag(scheduler):
    _, opts = problem_from_spec(_ring(study={"n_followers": [4], "scheduler": scheduler}))
    assert opts.study["scheduler"] == scheduler


@pytest.mark.parametrize("scheduler", ["file:///etc/passwd", "gpu", "a:b", 8786])
def test_a_malformed_scheduler_is_refused_even_with_the_flag(scheduler):
    with pytest.raises(SpecError, match="'study.scheduler' must be"):
        problem_from_spec(_ring(study={"n_followers": [4], "scheduler": scheduler}),
                          allow_remote_scheduler=True)


def test_the_help_explains_the_flags(capsys):
    with pytest.raises(SystemExit):
        cli.main(["design", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for word in ("--allow-remote-scheduler", "unpickles", "--max-memory", "--max-cases",
                 "--max-depth", "trusted" if "trusted" in text else "you control"):
        assert word in text


def test_with_the_flag_an_unreachable_scheduler_is_reported_as_such(tmp_path, capsys,
                                                                     monkeypatch):
    def no_scheduler(F, opts, out_dir):
        raise OSError(f"Timed out trying to connect to {opts['scheduler']} after 30 s")

    monkeypatch.setattr(cli, "study_run", no_scheduler)
    data = _ring(design={"gamma": 2.0, "eps": 0.29, "optimise": False},
                 simulation={"steps": 20, "disturbance_steps": 10},
                 study={"n_followers": [4], "scheduler": "tcp://127.0.0.1:1"})
    status, err, _ = _main(tmp_path, capsys, data, ["--allow-remote-scheduler"], quiet=True)
    assert status == 2 and "Traceback" not in err
    assert "Timed out trying to connect to tcp://127.0.0.1:1" in err
    assert "cannot write" not in err


def test_a_leader_too_large_for_the_lmi_is_refused_before_picos(tmp_path, capsys):
    # a 200th-order leader: PICOS's Kronecker coefficient matrices need about
    # 8 * 200**4 bytes = 11.9 GiB (numpy's kron failed with a raw MemoryError, rc 1)
    order = 200
    data = _ring()
    data["leader"] = {"A": [[0.5 if i == j else 0.0 for j in range(order)]
                            for i in range(order)], "m0": 1}
    data.pop("simulation", None)
    started = time.perf_counter()
    status, err, _ = _main(tmp_path, capsys, data)
    _refused(status, err, "leader.A", "order 200", "11.9 GiB", "--max-memory")
    assert time.perf_counter() - started < 10
