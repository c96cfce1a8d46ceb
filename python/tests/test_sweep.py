"""aperture.sweep: the points, one point at a time, and the table, checked
against the library's own runner and merge (the code of `aperture sweep
run` / `merge`), and mapped over a Dask LocalCluster."""

from __future__ import annotations

import math

import pytest

from conftest import EXAMPLES, peer

SPEC = EXAMPLES / "sweep_psf.toml"


def _without_seconds(csv_text: str) -> list[str]:
    return [line.rsplit(",", 1)[0] for line in csv_text.splitlines()]


def test_points_are_the_grid_with_the_last_axis_fastest():
    import aperture.sweep as sw

    pts = sw.points(SPEC)
    assert sw.count(SPEC) == len(pts) == 12
    assert [(p["optics.f_number"], p["optics.wavelength_nm"]) for p in pts[:4]] == [
        (2.0, 450),
        (2.0, 550),
        (2.0, 650),
        (2.8, 450),
    ]
    assert [p["index"] for p in pts] == list(range(12))
    assert len({p["seed"] for p in pts}) == 12


def test_run_point_gives_the_psf_numbers():
    import aperture.sweep as sw

    row = sw.run_point(SPEC, 4)
    assert (row["optics.f_number"], row["optics.wavelength_nm"]) == (2.8, 550)
    # the clear lens: Strehl 1, Airy first zero 1.21967 λN
    assert row["strehl"] == pytest.approx(1.0, abs=1e-9)
    assert row["airy_first_zero_um"] == pytest.approx(1.21967 * 0.55 * 2.8, rel=1e-3)
    assert row["seconds"] > 0


def test_rows_from_any_executor_make_the_merge_table(tmp_path):
    import aperture.sweep as sw

    summary = sw.run(SPEC, tmp_path / "out", workers=2)
    assert (summary["points"], summary["ran"], summary["failed"]) == (12, 12, 0)
    merged = sw.merge(tmp_path / "out")
    # rows in a shuffled order, as an executor returns them
    rows = [sw.run_point(SPEC, i) for i in (5, 0, 11, 3, 1, 2, 4, 6, 7, 8, 9, 10)]
    assert _without_seconds(sw.table(SPEC, rows)) == _without_seconds(merged)


def test_dask_local_cluster_reproduces_the_merge_table(tmp_path):
    distributed = peer("distributed")
    import aperture.sweep as sw

    sw.run(SPEC, tmp_path / "out", workers=2)
    merged = sw.merge(tmp_path / "out")
    n = sw.count(SPEC)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            futures = client.map(sw.run_point, [str(SPEC)] * n, range(n), pure=False)
            rows = client.gather(futures)
    assert _without_seconds(sw.table(SPEC, rows)) == _without_seconds(merged)


def test_incomplete_and_bad_input_raise_value_error(tmp_path):
    import aperture.sweep as sw

    sw.run(SPEC, tmp_path / "half", shard="0/2", workers=1)
    with pytest.raises(ValueError, match="6 of 12 points have no record"):
        sw.merge(tmp_path / "half")
    with pytest.raises(ValueError, match="shard = 2/2"):
        sw.run(SPEC, tmp_path / "x", shard="2/2")
    with pytest.raises(ValueError, match="the sweep has 12 points"):
        sw.run_point(SPEC, 12)
    bad = tmp_path / "bad.toml"
    bad.write_text(f'base = "{(EXAMPLES / "clear_f2.toml").as_posix()}"\ncommand = "psf"\n[[axis]]\nkey = "optics.f_number"\nvalues = [2.0, 0.1]\n')
    with pytest.raises(ValueError, match=r"point 1 \(optics.f_number = 0.1\)"):
        sw.points(bad)
    assert math.isfinite(sw.run_point(SPEC, 0)["energy_in_grid"])
