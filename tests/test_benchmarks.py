"""The benchmark script runs (quick sizes); it asserts its own consistency
checks (agreement of routes, naive vs vectorised simulation).  Not timed."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))


def test_benchmark_quick_runs():
    import run

    res = run.main(["--quick"])
    for row in res["modes_vs_direct"]:
        assert row["rel_gap"] < 1e-6
    assert res["components"]["ratio"] > 0
    assert res["simulation"]["ratio"] > 0
