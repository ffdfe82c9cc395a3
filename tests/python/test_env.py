"""dynchan.CrowdNavEnv: the Gymnasium conventions, termination, and experts scoring as `dynchan sim`."""

import numpy as np
import pytest

import dynchan

TIMING = ("plan_time", "decide_time")


def untimed(row):
    return {k: v for k, v in row.items() if not k.startswith(TIMING)}


@pytest.fixture
def corridor(tmp_path):
    """Two walkers along y = 0 and y = 10 at 0.5 m/s for 40 s: the workspace is [0, 20] x [0, 10].
    Trial 0 runs (0, 5) -> (20, 5) between them; trial 1 starts at (10, 0), in the first walker's way."""
    lines = [f"{t} {i} {t / 2} {y}" for t in range(41) for i, y in ((1, 0.0), (2, 10.0))]
    path = tmp_path / "corridor.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def run_episode(env, policy, trial):
    obs, info = env.reset(options={"trial": trial})
    total = 0.0
    if "outcome" in info:  # over before the first step (someone within 1 m of the start)
        return obs, total, True, False, info
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        if terminated or truncated:
            return obs, total, terminated, truncated, info


def test_reset_with_one_seed_gives_one_trial_and_observation(data_dir):
    env = dynchan.CrowdNavEnv("eth_univ", data_dir=data_dir)
    a, ia = env.reset(seed=5)
    b, ib = env.reset(seed=5)
    assert ia["trial_index"] == ib["trial_index"]
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    trials = {env.reset(seed=s)[1]["trial_index"] for s in range(6)}
    assert len(trials) > 1, "six seeds drew one trial"
    env.close()


def test_observations_and_actions_lie_in_their_spaces(data_dir):
    env = dynchan.CrowdNavEnv("ucy_zara01", data_dir=data_dir, max_pedestrians=8)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs), obs
    assert obs["pedestrians"].shape == (8, 4) and obs["pedestrians"].dtype == np.float64
    assert obs["ids"].dtype == np.int64 and obs["robot"].shape == (5,) and obs["goal"].shape == (2,)
    n = int(obs["mask"].sum())
    assert n == min(8, info["pedestrians_sensed"]) and np.all(obs["ids"][n:] == -1) and np.all(obs["ids"][:n] >= 0)
    d = np.hypot(*(obs["pedestrians"][:n, :2] - obs["robot"][:2]).T)
    assert np.all(np.diff(d) >= 0), "pedestrians nearest first"
    env.action_space.seed(3)
    action = env.action_space.sample()
    assert env.action_space.contains(action)
    obs, reward, terminated, truncated, info = env.step(action)
    assert env.observation_space.contains(obs) and isinstance(reward, float)
    assert info["time_s"] == pytest.approx(0.1)


def test_an_episode_driven_by_an_experts_decisions_scores_as_dynchan_sim(data_dir):
    reference = dynchan.run_trials("eth_hotel", data_dir=data_dir, planner="dc", trials=3).rows
    env = dynchan.CrowdNavEnv("eth_hotel", data_dir=data_dir)
    expert = env.expert("dc")
    for k in range(3):
        _, _, _, _, info = run_episode(env, expert.decide, k)
        assert untimed(info["trial"]) == untimed(reference[k]), k


# dc answers with commands (pure pursuit of its route at the planned speed), dc-paper with paths.
@pytest.mark.parametrize("data, action, planner",
                         [("ucy_zara01", "command", "dc"), ("ucy_zara01", "command", "dc-paper"),
                          ("eth_univ", "path", "dc-paper")])
def test_the_experts_actions_in_either_action_space_drive_as_dynchan_sim(data_dir, data, action, planner):
    reference = dynchan.run_trials(data, data_dir=data_dir, planner=planner, trials=2).rows
    env = dynchan.CrowdNavEnv(data, data_dir=data_dir, action=action)
    expert = env.expert(planner)
    for k in range(2):
        _, _, _, _, info = run_episode(env, expert.act, k)
        for column in ("outcome", "travel_time_s", "path_length_m", "min_distance_m", "cycles"):
            assert info["trial"][column] == reference[k][column], (k, column)


def test_driving_straight_between_the_walkers_reaches_the_goal(corridor):
    env = dynchan.CrowdNavEnv(corridor)
    top = env.action_space.high
    obs, total, terminated, truncated, info = run_episode(env, lambda obs: [top[0], 0.0], 0)
    assert info["outcome"] == "success" and terminated and not truncated
    assert np.hypot(*(obs["robot"][:2] - obs["goal"])) <= 0.5
    assert total == pytest.approx(20.0 - np.hypot(*(obs["robot"][:2] - obs["goal"])) + 10.0)


def test_standing_in_a_walkers_way_ends_in_a_collision(corridor):
    env = dynchan.CrowdNavEnv(corridor)
    obs, total, terminated, truncated, info = run_episode(env, lambda obs: [0.0, 0.0], 1)
    assert info["outcome"] == "collision" and terminated and not truncated
    assert info["reason"].startswith("pedestrian 1 within") and total == pytest.approx(-10.0)
    hit = obs["pedestrians"][list(obs["ids"]).index(1)]
    assert np.hypot(*(hit[:2] - obs["robot"][:2])) < 1.0, "the last observation is the moment of the hit"
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.0, 0.0])


def test_standing_clear_of_the_walkers_times_out(corridor):
    env = dynchan.CrowdNavEnv(corridor)
    obs, total, terminated, truncated, info = run_episode(env, lambda obs: np.zeros(2), 0)
    assert info["outcome"] == "timeout" and truncated and not terminated
    assert info["time_s"] == pytest.approx(env.trial_spec(0)["time_limit_s"])


def test_a_planners_own_status_words_count_its_cycles_without_a_solution(corridor):
    env = dynchan.CrowdNavEnv(corridor)
    actions = [{"command": [0.0, 0.0], "status": "wait"}, {"command": [0.0, 0.0], "ok": False},
               {"command": [0.0, 0.0], "status": "no_path"}]
    env.reset(options={"trial": 0})
    for action in actions:
        _, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step([env.action_space.high[0], 0.0])
    assert info["outcome"] == "success"
    assert info["trial"]["no_solution_cycles"] == 2 and info["trial"]["planner_status"] == "ok"


def test_a_synthetic_episode_has_the_synthetic_schedule(data_dir):
    env = dynchan.CrowdNavEnv(synthetic=True, sensor_range_m=5.0, trials=4)
    assert env.num_trials == 4 and env.crowd == "synthetic"
    obs, info = env.reset(options={"trial": 1})
    assert np.all(np.hypot(*(obs["pedestrians"][obs["mask"] == 1, :2] - obs["robot"][:2]).T) <= 5.0)


def test_bad_actions_and_options_raise_errors_that_name_them(corridor):
    env = dynchan.CrowdNavEnv(corridor, action="path")
    with pytest.raises(RuntimeError, match="before reset"):
        env.step([0.0, 0.0])
    env.reset(options={"trial": 0})
    for bad, message in (([np.nan, 0.0], "not finite"), ([1.0, 2.0, 3.0], "2 numbers"),
                         ({"points": [[0, 0], [1, 0]], "times_s": [1.0, 0.5]}, "non-decreasing"),
                         ({"points": [[0, 0]], "times_s": [0, 1]}, "times_s has 2 entries, points 1"),
                         ({"speed": 1}, "unknown action key"),
                         ({"command": [0, 0], "status": "waiting"}, "unknown status 'waiting' \\(known: ok, "),
                         ({"command": [0, 0], "status": "no_path", "ok": True}, "ok = True contradicts status 'no_path'")):
        with pytest.raises(ValueError, match=message):
            env.step(bad)
    with pytest.raises(IndexError):
        env.reset(options={"trial": env.num_trials})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"trail": 1})
    with pytest.raises(ValueError, match="answers with commands"):
        env.expert("orca").act()
    with pytest.raises(ValueError, match="unknown planner 'nope'"):
        env.expert("nope")
    with pytest.raises(ValueError, match="current observation"):
        env.expert("dc").decide({"robot": np.zeros(5)})
    with pytest.raises(ValueError, match="action must be 'command' or 'path'"):
        dynchan.CrowdNavEnv(corridor, action="velocity")
