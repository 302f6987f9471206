"""The engine benchmark runs end to end (tiny tick counts) and reports what it promises."""

from __future__ import annotations

from gridbot.engine import bench


def test_bench_reports_both_backends_identical():
    res = bench.run(n_ticks=100, chunk=100)  # fewer ticks than two chunks: still both kinds
    for key in ("numpy_us_per_tick", "numba_us_per_tick", "n_neurons", "mean_spikes_per_tick"):
        assert res[key] > 0, key
    assert res["numba_compile_s"] >= 0  # ~0 when an earlier test compiled the kernel
    assert res["backends_identical"] is True
    assert res["n_neurons"] == 1626
    assert res["numba_cache"] in ("hit", "miss", "already compiled in this process")
    assert 5 < res["mean_spikes_per_tick"] < 200  # sparse, but not silent
