"""dynchan: the Dynamic Channel crowd-navigation planner and its benchmark, from Python.

The planner (plan, ChannelPlanner, Scene), the ETH/UCY readers (load_dataset) and the scenes' and
results' numpy views come from the C++ library (dynchan._core). The simulator is an environment with
the Gymnasium conventions (CrowdNavEnv, dynchan.env), run_trials and bench run `dynchan sim` and
`dynchan bench`, and sweep runs a parameter grid of the comparison on a Dask cluster
(dynchan.sweeps). Every error is a Python exception carrying the message the dynchan CLI prints:
ValueError for bad input (DatasetError, a ValueError, for bad trajectory data) and
FileNotFoundError for a data set that is not there.
"""

from dynchan._core import (
    ChannelPlanner,
    Dataset,
    DatasetError,
    PlanResult,
    Scene,
    __version__,
    csv_without_timing,
    load_dataset,
    plan,
    planner_names,
    planner_params,
    without_timing,
)
from dynchan.env import CrowdNavEnv, Expert, RewardConfig
from dynchan.runs import BenchRun, Trials, bench, run_trials
from dynchan.sweeps import SweepResult, sweep


def _dataset_to_dataframe(self):
    """Every sample as a pandas DataFrame (columns id, t_s, x, y); needs python3-pandas."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("Dataset.to_dataframe needs pandas (Debian: python3-pandas)") from e
    return pandas.DataFrame(self.samples())


Dataset.to_dataframe = _dataset_to_dataframe

__all__ = [
    "BenchRun",
    "ChannelPlanner",
    "CrowdNavEnv",
    "Expert",
    "RewardConfig",
    "SweepResult",
    "Trials",
    "bench",
    "csv_without_timing",
    "planner_names",
    "run_trials",
    "sweep",
    "without_timing",
    "Dataset",
    "DatasetError",
    "PlanResult",
    "Scene",
    "__version__",
    "load_dataset",
    "plan",
    "planner_params",
]
