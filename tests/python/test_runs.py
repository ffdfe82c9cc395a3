"""dynchan.run_trials and dynchan.bench against `dynchan sim` and `dynchan bench`."""

import json
import os

import pytest

import dynchan


def read(path):
    with open(path) as f:
        return f.read()


def same_trials(cli_csv, cli_summary, trials):
    assert dynchan.csv_without_timing(read(cli_csv)) == dynchan.csv_without_timing(trials.csv)
    assert dynchan.without_timing(json.loads(read(cli_summary))) == dynchan.without_timing(trials.summary)


@pytest.mark.parametrize("args, kwargs", [
    (["--data", "eth_hotel", "--trials", "3"], dict(data="eth_hotel", trials=3)),
    (["--data", "ucy_univ", "--trials", "2", "--planner", "gvo", "--param", "samples=20", "--jobs", "2"],
     dict(data="ucy_univ", trials=2, planner="gvo", params={"samples": 20}, jobs=2)),
    (["--synthetic", "--trials", "2", "--sensor-range-m", "5", "--seed", "7"],
     dict(synthetic=True, trials=2, sensor_range_m=5.0, seed=7)),
])
def test_run_trials_gives_the_trials_of_dynchan_sim(cli, data_dir, tmp_path, args, kwargs):
    data = ["--data-dir", data_dir] if "data" in kwargs else []
    cli.run("sim", *args, *data, "--out", tmp_path / "cli.csv", "--summary", tmp_path / "cli.json")
    ours = dynchan.run_trials(**kwargs, data_dir=data_dir if "data" in kwargs else None,
                              out=tmp_path / "py.csv", summary=tmp_path / "py.json")
    same_trials(tmp_path / "cli.csv", tmp_path / "cli.json", ours)
    same_trials(tmp_path / "py.csv", tmp_path / "py.json", ours)
    assert len(ours) == kwargs["trials"] and set(ours.rows[0]) == set(read(tmp_path / "cli.csv").splitlines()[0].split(","))
    assert isinstance(ours.rows[0]["travel_time_s"], (int, float)) and ours.rows[0]["outcome"] in ("success", "collision", "timeout", "error")


def test_bad_sim_options_raise_the_cli_messages(cli, data_dir):
    for args, kwargs in ((["--planner", "nope"], dict(planner="nope")),
                         (["--planner", "gvo", "--param", "samples=0"], dict(planner="gvo", params={"samples": 0})),
                         (["--param", "horizon=3"], dict(params={"horizon": 3}))):
        message = cli.error("sim", "--data", "eth_hotel", "--data-dir", data_dir, "--trials", "1", *args)
        with pytest.raises(ValueError) as e:
            dynchan.run_trials("eth_hotel", data_dir=data_dir, trials=1, **kwargs)
        assert str(e.value) == message
    with pytest.raises(ValueError, match="synthetic trials need trials=N"):
        dynchan.run_trials(synthetic=True)
    with pytest.raises(ValueError, match=r"trials must be 'paper' or a whole number in \[1, "):
        dynchan.run_trials("eth_hotel", data_dir=data_dir, trials=0)
    with pytest.raises(ValueError, match="simulation parameter sensor_range_m"):
        dynchan.run_trials("eth_hotel", data_dir=data_dir, trials=1, sensor_range_m=-1.0)
    with pytest.raises(FileNotFoundError):
        dynchan.run_trials("no_such_set", data_dir=data_dir)


def test_bench_writes_the_cells_of_dynchan_bench_and_resumes(cli, data_dir, tmp_path):
    a, b = tmp_path / "cli", tmp_path / "py"
    code, _, err = cli.run("bench", "comparison", "--data-dir", data_dir, "--planners", "dc,wait-and-go", "--trials", "2",
                           "--param", "horizon_s=6", "--out", a, "--no-report")
    assert code == 0, err
    run = dynchan.bench("comparison", data_dir=data_dir, planners=["dc", "wait-and-go"], trials=2,
                        params={"horizon_s": 6.0}, out=b)
    assert len(run.cells) == 10 and all(c["ran"] for c in run.cells)
    for c in run.cells:
        cell = os.path.join(c["experiment"], c["group"], c["planner"])
        assert dynchan.csv_without_timing(read(a / (cell + ".csv"))) == dynchan.csv_without_timing(read(b / (cell + ".csv"))), cell
        assert dynchan.without_timing(json.loads(read(a / (cell + ".json")))) == dynchan.without_timing(c["summary"]), cell
        assert c["summary"]["params"]["planner"]["horizon_s"] == 6.0
    assert dynchan.without_timing(json.loads(read(a / "comparison.json")))["cells"] == \
        dynchan.without_timing(run.aggregates[0])["cells"]
    assert len(run.rows) == 20 and {"experiment", "group", "planner", "outcome"} <= set(run.rows[0])
    again = dynchan.bench("comparison", data_dir=data_dir, planners=["dc", "wait-and-go"], trials=2,
                          params={"horizon_s": 6.0}, out=b)
    assert not any(c["ran"] for c in again.cells) and again.rows == run.rows


def test_bad_bench_options_raise_errors_that_name_them(cli, data_dir, tmp_path):
    message = cli.error("bench", "comparison", "--data-dir", data_dir, "--planners", "dc,dc", "--out", tmp_path / "x")
    with pytest.raises(ValueError) as e:
        dynchan.bench("comparison", data_dir=data_dir, planners=["dc", "dc"], out=tmp_path / "y")
    assert str(e.value) == message
    with pytest.raises(ValueError, match="shard must be K/N"):
        dynchan.bench("scaling", shard="3/2", out=tmp_path / "z")
    with pytest.raises(ValueError, match="paper, comparison, observability or scaling"):
        dynchan.bench("compare")
    with pytest.raises(FileNotFoundError, match="no data set 'nope' under"):
        dynchan.bench("comparison", data_dir=data_dir, datasets=["nope"])
    assert not (tmp_path / "y").exists()
