"""dynchan.sweep on a two-worker LocalCluster against the serial bench, and its resume."""

import json
import os

import pytest

import dynchan

distributed = pytest.importorskip("dask.distributed")

GRID = {"horizon_s": [4.0, 8.0], "k_threat_s": [0.4]}
SETS = ["eth_hotel", "ucy_zara01"]


def read(path):
    with open(path) as f:
        return f.read()


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as c:
            yield c


def test_a_two_worker_sweep_equals_the_serial_bench_and_resumes(client, data_dir, tmp_path):
    rows = dynchan.sweep(GRID, SETS, ["dc"], client, out=tmp_path / "sweep", data_dir=data_dir, trials=2)
    assert len(rows) == 4 and all(r["ran"] for r in rows)
    for point in dynchan.sweeps.grid_points(GRID):
        serial = dynchan.bench("comparison", data_dir=data_dir, datasets=SETS, planners=["dc"], params=point, trials=2,
                               out=tmp_path / "serial" / dynchan.sweeps.point_folder(point))
        for c in serial.cells:
            row = next(r for r in rows if r["dataset"] == c["group"] and all(r[k] == v for k, v in point.items()))
            cell = os.path.join(row["out"], "comparison", c["group"], "dc")
            assert dynchan.csv_without_timing(read(cell + ".csv")) == \
                dynchan.csv_without_timing(read(os.path.join(serial.out, "comparison", c["group"], "dc.csv")))
            assert dynchan.without_timing(json.loads(read(cell + ".json"))) == dynchan.without_timing(c["summary"])
            assert row["success_rate"] == c["summary"]["success_rate"] and row["trials"] == 2
    again = dynchan.sweep(GRID, SETS, ["dc"], client, out=tmp_path / "sweep", data_dir=data_dir, trials=2)
    assert not any(r["ran"] for r in again)
    os.remove(os.path.join(rows[1]["out"], "comparison", rows[1]["dataset"], "dc.json"))  # an interrupted cell
    resumed = dynchan.sweep(GRID, SETS, ["dc"], client, out=tmp_path / "sweep", data_dir=data_dir, trials=2)
    assert [r["ran"] for r in resumed] == [False, True, False, False]
    assert [dynchan.without_timing({k: v for k, v in r.items() if k != "ran"}) for r in resumed] == \
        [dynchan.without_timing({k: v for k, v in r.items() if k != "ran"}) for r in rows]


def test_a_bad_grid_fails_before_any_cluster_starts(data_dir, tmp_path):
    with pytest.raises(ValueError, match="grid must be a non-empty dict"):
        dynchan.sweep([], SETS, ["dc"], out=tmp_path)
    with pytest.raises(ValueError, match="non-empty list"):
        dynchan.sweep({"horizon_s": []}, SETS, ["dc"], out=tmp_path)
    with pytest.raises(ValueError, match="planner gvo has no parameter 'k_threat_s'"):
        dynchan.sweep({"k_threat_s": [0.2]}, SETS, ["gvo"], out=tmp_path, data_dir=data_dir)
    assert not os.listdir(tmp_path)
