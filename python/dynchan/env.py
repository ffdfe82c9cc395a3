"""The simulator as an environment with the Gymnasium conventions.

One episode is one trial of the paper's protocol on a data set (or of the synthetic crowd of the
observability experiment), run by the simulator itself (sim::run_trial): the same crowd replay,
robot model, collision and goal tests and time limit as `dynchan sim`. Each step is one control
cycle (1 / control_hz s).

reset(seed=None, options=None) -> (obs, info); options={"trial": k} picks trial k of the schedule,
otherwise the trial is drawn from the environment's generator (seeded by seed). step(action) ->
(obs, reward, terminated, truncated, info): terminated on success (within goal_tolerance_m of the
goal), collision (a pedestrian centre within 1 m) or a simulation error; truncated at the time
limit (one cycle of the recording). A trial whose start a pedestrian already blocks (within 1 m)
is over at reset: info then holds its "outcome" and step() raises until the next reset().

Actions: a command [speed_mps, steering_rad] (the car's desired speed and steering, clamped to its
limits), or a path {"points": K x 2, "times_s": K} that the simulator tracks by pure pursuit, as it
tracks the planners' paths; a dict may add "status" (one of the planners' status words, e.g. "ok",
"no_solution") and "ok" (False counts the cycle in the trial's no_solution_cycles; alone it stands for
status "ok" or "no_solution", and it must agree with a status given). action="command" (the default) or "path" chooses which action_space
describes; step() accepts both.

Observations: "robot" [x, y, heading_rad, speed_mps, steering_rad], "goal" [x, y], and the sensed
pedestrians nearest first, padded to max_pedestrians: "pedestrians" (x, y, vx, vy) rows, "ids"
(-1 when padding) and "mask" (1 for a real row). info["pedestrians_dropped"] counts the sensed
pedestrians beyond max_pedestrians.

Reward: progress * (the decrease of the distance to the goal, m) + step_s * (the step's duration,
s) each step, plus success or collision at the end: RewardConfig's defaults are progress 1 per m,
success 10, collision -10, step_s 0. Scores equal to `dynchan sim`'s are in info["trial"] at the end
(the trials.csv row).

env.expert(name, **params) is a built-in planner (dynchan.planner_names()) acting on the current
observation: expert.decide() is its decision as an action (the environment then scores exactly as
`dynchan sim --planner name`), expert.act() the same in the action_space's form.
"""

import dataclasses
import math
import weakref

import numpy as np

from dynchan import _core, spaces
from dynchan._rows import csv_rows

try:
    import gymnasium as _gym
except ImportError:
    _gym = None

ENV_ID = "dynchan/CrowdNav-v0"


@dataclasses.dataclass
class RewardConfig:
    """Weights of the reward: per metre of progress to the goal, at success, at collision, per second."""

    progress: float = 1.0  # per m the distance to the goal decreases (negative when it grows)
    success: float = 10.0  # once, on reaching the goal
    collision: float = -10.0  # once, on a collision
    step_s: float = 0.0  # per second of simulated time (a negative value rewards speed)


class _Base:
    """What gymnasium.Env provides, for when gymnasium is not installed."""

    metadata = {"render_modes": []}
    render_mode = None
    spec = None

    @property
    def unwrapped(self):
        return self

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False


class CrowdNavEnv(_gym.Env if _gym is not None else _Base):
    """One paper-protocol trial per episode; see the module's documentation."""

    metadata = {"render_modes": []}

    def __init__(self, data=None, *, synthetic=False, data_dir=None, format="auto", fps=None, homography=None,
                 trials="paper", start_interval_s=3.0, sensor_range_m=None, control_hz=10.0, seed=1,
                 action="command", max_pedestrians=32, path_points=32, reward=None):
        if action not in ("command", "path"):
            raise ValueError(f"action must be 'command' or 'path', got {action!r}")
        if not (isinstance(max_pedestrians, int) and max_pedestrians >= 1):
            raise ValueError(f"max_pedestrians must be a whole number >= 1, got {max_pedestrians!r}")
        if not (isinstance(path_points, int) and path_points >= 1):
            raise ValueError(f"path_points must be a whole number >= 1, got {path_points!r}")
        if synthetic and trials == "paper":
            trials = _core.Bench("observability").config()["observability"]["trials"]
        self._setup = _core.TrialSetup(data, data_dir=data_dir, format=format, fps=fps, homography=homography,
                                       synthetic=synthetic, trials=trials, start_interval_s=start_interval_s,
                                       sensor_range_m=sensor_range_m, control_hz=control_hz, seed=seed)
        self._session = _core.TrialSession(self._setup)
        self._action_kind = action
        self._max_peds = max_pedestrians
        self._reward = reward if reward is not None else RewardConfig()
        self._dt = 1.0 / control_hz
        self._experts = weakref.WeakSet()
        self._rng = None
        self._obs = None
        self._trial = None
        limits = self._setup.limits["robot"]
        steer = limits["max_steering_rad"]
        if action == "command":
            self.action_space = spaces.Box(np.array([0.0, -steer]), np.array([limits["max_speed_mps"], steer]),
                                           dtype=np.float64)
        else:
            self.action_space = spaces.Dict({
                "points": spaces.Box(-np.inf, np.inf, shape=(path_points, 2), dtype=np.float64),
                "times_s": spaces.Box(0.0, np.inf, shape=(path_points,), dtype=np.float64)})
        inf = np.inf
        self.observation_space = spaces.Dict({
            "robot": spaces.Box(np.array([-inf, -inf, -inf, 0.0, -steer]), np.array([inf, inf, inf, inf, steer]),
                                dtype=np.float64),
            "goal": spaces.Box(-inf, inf, shape=(2,), dtype=np.float64),
            "pedestrians": spaces.Box(-inf, inf, shape=(max_pedestrians, 4), dtype=np.float64),
            "ids": spaces.Box(-1, np.iinfo(np.int64).max, shape=(max_pedestrians,), dtype=np.int64),
            "mask": spaces.MultiBinary(max_pedestrians)})

    @property
    def crowd(self):
        """The data set's name, or "synthetic"."""
        return self._setup.name

    @property
    def num_trials(self):
        """Trials in the schedule (reset's options={"trial": k} takes k in [0, num_trials))."""
        return len(self._setup)

    def trial_spec(self, k):
        """Trial k of the schedule: index, start_time_s, start, goal, heading_rad, time_limit_s, seed."""
        return self._setup.spec(k)

    def reset(self, *, seed=None, options=None):
        if _gym is not None:
            super().reset(seed=seed)
            self._rng = self.np_random
        elif seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        options = dict(options or {})
        trial = options.pop("trial", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)} (known: trial)")
        if trial is None:
            trial = int(self._rng.integers(len(self._setup)))
        if isinstance(trial, bool) or not isinstance(trial, (int, np.integer)):
            raise ValueError(f"options['trial'] must be a whole number, got {trial!r}")
        self._session.start(int(trial))
        self._trial = int(trial)
        for e in self._experts:
            e._reset(self._session.seed)
        obs, info = self._observe()
        self._distance = self._goal_distance(obs)
        info["trial_index"] = self._trial
        return obs, info

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("step() before reset()")
        if self._session.done:
            raise RuntimeError("the episode has ended: call reset()")
        self._session.step(action)
        obs, info = self._observe()
        d = self._goal_distance(obs)
        reward = self._reward.progress * (self._distance - d) + self._reward.step_s * self._dt
        self._distance = d
        terminated = truncated = False
        if self._session.done:
            outcome = info["outcome"]
            if outcome == "success":
                reward += self._reward.success
            elif outcome == "collision":
                reward += self._reward.collision
            truncated = outcome == "timeout"
            terminated = not truncated
        return obs, float(reward), terminated, truncated, info

    def expert(self, name, **params):
        """A built-in planner acting on this environment's observations (see Expert)."""
        return Expert(self, name, params)

    def close(self):
        self._session.close()
        self._obs = None

    # --- internals ---

    def _goal_distance(self, obs):
        return math.dist(obs["robot"][:2], obs["goal"])

    def _observe(self):
        raw = self._session.observation()
        robot = raw["robot"]
        n = len(raw["ids"])
        order = np.argsort(np.hypot(raw["positions"][:, 0] - robot[0], raw["positions"][:, 1] - robot[1]), kind="stable")
        keep = order[: self._max_peds]
        peds = np.zeros((self._max_peds, 4))
        ids = np.full(self._max_peds, -1, dtype=np.int64)
        mask = np.zeros(self._max_peds, dtype=np.int8)
        peds[: len(keep), :2] = raw["positions"][keep]
        peds[: len(keep), 2:] = raw["velocities"][keep]
        ids[: len(keep)] = raw["ids"][keep]
        mask[: len(keep)] = 1
        obs = {"robot": robot, "goal": raw["goal"], "pedestrians": peds, "ids": ids, "mask": mask}
        info = {"time_s": raw["time_s"], "pedestrians_sensed": n, "pedestrians_dropped": max(0, n - self._max_peds)}
        if self._session.done:
            row = csv_rows(self._session.result_csv())[0]
            info.update(outcome=row["outcome"], reason=row["reason"], trial=row)
        self._obs = obs
        return obs, info


class Expert:
    """A built-in planner (dynchan.planner_names()) deciding on its environment's current observation.

    It is reset with the trial's seed at every reset(), as `dynchan sim` resets its planner, and keeps
    its memory between cycles: to score as `dynchan sim --planner NAME`, make it before reset() and
    ask it every step.
    """

    def __init__(self, env, name, params):
        self._env = env
        self._core = _core.Expert(name, params or None)
        env._experts.add(self)
        if env._obs is not None:
            self._reset(env._session.seed)

    @property
    def name(self):
        return self._core.name

    @property
    def params(self):
        """Every parameter in use, by name."""
        return self._core.params

    def _reset(self, seed):
        self._core.reset(seed)

    def _check(self, obs):
        if obs is not None and obs is not self._env._obs:
            raise ValueError("an expert decides on its environment's current observation (the one step() or reset() returned last)")

    def decide(self, obs=None):
        """The planner's decision as an action: {"points", "times_s"} or {"command"}, with its "ok" and "status"."""
        self._check(obs)
        return self._env._session.decide(self._core)

    def act(self, obs=None):
        """The decision in the action_space's form: a command (a path tracked by pure pursuit, as the
        simulator would) or a path (ValueError for a planner that answers with commands)."""
        d = self.decide(obs)
        if self._env._action_kind == "command":
            return d["command"] if "command" in d else self._env._session.pursue(d)
        if "points" not in d:
            raise ValueError(f"planner {self.name} answers with commands, not paths: use action='command'")
        return {"points": d["points"], "times_s": d["times_s"]}

    __call__ = act


def make(data=None, **kwargs):
    """CrowdNavEnv(data, **kwargs); gymnasium.make("dynchan/CrowdNav-v0", ...) where gymnasium is installed."""
    return CrowdNavEnv(data, **kwargs)


if _gym is not None and ENV_ID not in _gym.registry:
    _gym.register(id=ENV_ID, entry_point="dynchan.env:CrowdNavEnv")
