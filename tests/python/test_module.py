"""dynchan.plan, dynchan.ChannelPlanner, dynchan.Scene and dynchan.load_dataset against the CLI."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import dynchan
from conftest import without_timing


def scene_of(path):
    with open(path) as f:
        return json.load(f)


def test_a_plan_from_the_scene_dict_equals_the_cli_plan_of_the_same_file(cli, examples):
    assert examples, "no examples/*.json"
    for path in examples:
        ours = dynchan.plan(scene_of(path)).to_dict()
        theirs = cli.json("plan", path)
        assert without_timing(ours) == without_timing(theirs), path.name


def test_keyword_parameters_plan_as_the_scene_file_params_do(cli, examples, tmp_path):
    doc = scene_of(examples[0])
    doc["params"] = {"horizon_s": 4.0, "k_threat_s": 0.8}
    file = tmp_path / "scene.json"
    file.write_text(json.dumps(doc))
    theirs = cli.json("plan", file)
    del doc["params"]
    ours = dynchan.plan(doc, horizon_s=4.0, k_threat_s=0.8)
    assert without_timing(ours.to_dict()) == without_timing(theirs)
    assert ours.params["horizon_s"] == 4.0 and ours.params["d_thresh"] == 3.0


def test_the_result_is_numpy_arrays_of_documented_shapes_and_dtypes(examples):
    r = dynchan.plan(scene_of(examples[0]))
    assert r.ok and r.status == "ok"
    k = len(r.points)
    assert r.points.shape == (k, 2) and r.points.dtype == np.float64 and k > 1
    assert r.times_s.shape == (k,) and r.times_s.dtype == np.float64
    assert np.all(np.diff(r.times_s) >= 0)
    assert r.channel.ndim == 2 and r.channel.shape[1] == 3 and r.channel.dtype == np.int64
    assert r.circles.shape == (len(r.circle_ids), 3) and r.circle_ids.dtype == np.int64
    assert r.local_free_circle.shape == (3,)
    assert len(r.gates) == len(r.to_dict()["gates"]) and r.gates[0]["point"].shape == (2,)
    assert set(r.timing_us) == {"triangulation", "search", "funnel", "total"}
    assert abs(r.duration_s - r.times_s[-1]) < 1e-9


def test_a_scene_of_numpy_arrays_plans_as_its_dict_does(examples):
    for path in examples:
        doc = scene_of(path)
        peds = doc["pedestrians"]
        scene = dynchan.Scene(
            doc["robot"]["position"], doc["goal"],
            positions=np.array([p["position"] for p in peds], dtype=float).reshape(-1, 2),
            velocities=np.array([p["velocity"] for p in peds], dtype=float).reshape(-1, 2),
            ids=np.array([p["id"] for p in peds], dtype=np.int64),
            heading_rad=doc["robot"].get("heading", 0.0), speed_mps=doc["robot"].get("speed", 0.0),
            workspace=[doc["workspace"]["min"], doc["workspace"]["max"]] if "workspace" in doc else None)
        params = doc.get("params", {})
        a = without_timing(dynchan.plan(scene, **params).to_dict())
        b = without_timing(dynchan.plan(doc).to_dict())
        assert a == b, path.name
        assert len(scene) == len(peds) and scene.positions.shape == (len(peds), 2)
        assert dynchan.Scene.from_dict(doc).to_dict() == scene.to_dict()


def test_a_channel_planner_replanning_gives_the_results_of_plan(examples):
    planner = dynchan.ChannelPlanner(horizon_s=6.0)
    for _ in range(2):
        for path in examples:
            doc = scene_of(path)
            doc.pop("params", None)
            assert without_timing(planner.plan(doc).to_dict()) == without_timing(dynchan.plan(doc, horizon_s=6.0).to_dict())
    assert planner.params["horizon_s"] == 6.0


def bad_scenes(doc):
    """(what, scene document) pairs the CLI refuses with exit code 2."""
    yield "unknown key", {**doc, "robt": {}}
    yield "start on goal", {**doc, "goal": doc["robot"]["position"]}
    peds = [dict(p) for p in doc["pedestrians"]]
    peds[0]["id"] = -3
    yield "negative id", {**doc, "pedestrians": peds}
    yield "bad parameter", {**doc, "params": {"channel_candidates": 2.5}}
    yield "unknown parameter", {**doc, "params": {"horizon": 3}}
    yield "string for a number", {**doc, "goal": ["a", 1]}


def test_every_bad_scene_raises_value_error_with_the_cli_message(cli, examples, tmp_path):
    doc = scene_of(examples[0])
    for what, bad in bad_scenes(doc):
        file = tmp_path / "bad.json"
        file.write_text(json.dumps(bad))
        message = cli.error("plan", file)
        with pytest.raises(ValueError) as e:
            dynchan.plan(bad)
        assert str(e.value) == message, what


def test_bad_arrays_and_keywords_raise_value_errors_naming_them():
    with pytest.raises(ValueError, match="positions must be an N x 2 array"):
        dynchan.Scene([0, 0], [5, 0], positions=[1, 2, 3])
    with pytest.raises(ValueError, match="velocities has 1 rows, positions 2"):
        dynchan.Scene([0, 0], [5, 0], positions=[[1, 2], [3, 4]], velocities=[[0, 0]])
    with pytest.raises(ValueError, match="ids must be integers"):
        dynchan.Scene([0, 0], [5, 0], positions=[[1, 2]], ids=[1.5])
    with pytest.raises(ValueError, match="duplicate"):
        dynchan.plan(dynchan.Scene([0, 0], [5, 0], positions=[[1, 2], [3, 4]], ids=[7, 7]))
    with pytest.raises(ValueError, match="^params.sample_step_m: expected a number"):
        dynchan.plan(dynchan.Scene([0, 0], [5, 0]), sample_step_m=0)
    with pytest.raises(ValueError, match="^params.nope: unknown parameter"):
        dynchan.ChannelPlanner(nope=1)
    with pytest.raises(TypeError):
        dynchan.plan("scene.json")


def test_planner_params_lists_every_parameter_the_plan_reports():
    names = [p["name"] for p in dynchan.planner_params()]
    reported = dynchan.plan(dynchan.Scene([0, 0], [5, 0])).params
    assert set(names) | {"d_thresh"} == set(reported)
    horizon = next(p for p in dynchan.planner_params() if p["name"] == "horizon_s")
    assert horizon["unit"] == "s" and horizon["infinity_allowed"] and horizon["default"] == reported["horizon_s"]
    counts = {p["name"]: p["default"] for p in dynchan.planner_params() if p["integer"]}
    assert counts == {"max_expansions": 0, "state_expansions": 3, "channel_candidates": 4, "passing_rounds": 0,
                      "exit_circles": 0, "alternatives": 0}
    assert all(type(v) is int for v in counts.values())


def test_planner_params_of_any_planner_come_from_its_field_table():
    for planner in dynchan.planner_names():
        names = {p["name"] for p in dynchan.planner_params(planner)}
        assert names, planner
    gvo = {p["name"]: p for p in dynchan.planner_params("gvo")}
    assert gvo["samples"]["integer"] and gvo["samples"]["default"] == 40 and gvo["samples"]["max"] == 10000
    assert {p["name"] for p in dynchan.planner_params("dc")} >= {"r_obs", "clearance_m", "route_period"}
    with pytest.raises(ValueError, match="unknown planner 'teleport' \\(known: dc, "):
        dynchan.planner_params("teleport")


def test_a_data_set_by_name_has_the_tracks_of_stats_json(data_dir):
    with open(f"{data_dir}/stats.json") as f:
        stats = json.load(f)
    ds = dynchan.load_dataset("eth_univ", data_dir=data_dir)
    s = stats["eth_univ"]
    assert ds.name == "eth_univ" and len(ds) == s["n_pedestrians"] and ds.n_samples == s["n_observations"]
    assert ds.t_first_s == pytest.approx(s["t_first_s"]) and ds.t_last_s == pytest.approx(s["t_last_s"])
    b = s["bbox_m"]
    assert np.allclose(ds.workspace, [[b["x_min"], b["y_min"]], [b["x_max"], b["y_max"]]], atol=1e-6)
    ids = ds.ids
    assert ids.dtype == np.int64 and np.all(np.diff(ids) > 0) and ids[-1] == s["max_ped_id"]
    track = ds.track(int(ids[0]))
    assert track.shape[1] == 3 and track.dtype == np.float64 and np.all(np.diff(track[:, 0]) > 0)
    flat = ds.samples()
    assert len(flat["t_s"]) == ds.n_samples and set(flat) == {"id", "t_s", "x", "y"}
    crowd = ds.observe(ds.t_first_s + 100.0)
    assert crowd["positions"].shape == (len(crowd["ids"]), 2) == crowd["velocities"].shape


def test_the_dataframe_view_holds_every_sample(data_dir):
    pandas = pytest.importorskip("pandas")
    ds = dynchan.load_dataset("ucy_zara01", data_dir=data_dir)
    df = ds.to_dataframe()
    assert isinstance(df, pandas.DataFrame) and list(df.columns) == ["id", "t_s", "x", "y"] and len(df) == ds.n_samples


def test_a_plain_text_file_reads_as_the_cli_reads_it(cli, tmp_path):
    good = tmp_path / "walk.txt"
    good.write_text("# time_s id x y\n0 1 0 0\n1 1 1 0\n0 2 0 5\n1 2 1 5\n")
    ds = dynchan.load_dataset(good)
    assert ds.name == "walk" and list(ds.ids) == [1, 2] and np.array_equal(ds.track(2), [[0, 0, 5], [1, 1, 5]])
    with pytest.raises(KeyError):
        ds.track(3)


def test_missing_and_bad_data_raise_the_cli_messages(cli, tmp_path, data_dir):
    message = cli.error("sim", "--data", "no_such_set", "--data-dir", data_dir)
    with pytest.raises(FileNotFoundError) as e:
        dynchan.load_dataset("no_such_set", data_dir=data_dir)
    assert str(e.value) == message
    bad = tmp_path / "bad.txt"
    bad.write_text("0 1 0 0\n1 1 x 0\n")
    message = cli.error("sim", "--data", bad)
    with pytest.raises(dynchan.DatasetError) as e:
        dynchan.load_dataset(bad)
    assert str(e.value) == message and isinstance(e.value, ValueError)
    with pytest.raises(ValueError, match="format must be auto, biwi, ucy or txt"):
        dynchan.load_dataset(bad, format="csv")
    with pytest.raises(ValueError, match="fps must be a finite number > 0"):
        dynchan.load_dataset("eth_univ", data_dir=data_dir, fps=0)


def test_the_installed_package_imports_from_the_prefix_pythonpath_names(tmp_path):
    build = os.environ.get("DYNCHAN_BUILD_DIR")
    if not build:
        pytest.fail("DYNCHAN_BUILD_DIR is not set (CTest sets it to the build tree)")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"
    code = "import dynchan; print(dynchan.__file__); print(dynchan.plan(dynchan.Scene([0, 0], [5, 0])).status)"
    env = {**os.environ, "PYTHONPATH": str(site)}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path, check=True)
    where, status = p.stdout.split()
    assert where.startswith(str(site)) and status == "ok"
