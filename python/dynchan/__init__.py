"""dynchan: the Dynamic Channel crowd-navigation planner and its benchmark, from Python.

The planner (plan, ChannelPlanner, Scene), the ETH/UCY readers (load_dataset) and the scenes' and
results' numpy views come from the C++ library (dynchan._core); every error is a Python exception
carrying the message the dynchan CLI prints: ValueError for bad input (DatasetError, a ValueError,
for bad trajectory data) and FileNotFoundError for a data set that is not there.
"""

from dynchan._core import (
    ChannelPlanner,
    Dataset,
    DatasetError,
    PlanResult,
    Scene,
    __version__,
    load_dataset,
    plan,
    planner_params,
)


def _dataset_to_dataframe(self):
    """Every sample as a pandas DataFrame (columns id, t_s, x, y); needs python3-pandas."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("Dataset.to_dataframe needs pandas (Debian: python3-pandas)") from e
    return pandas.DataFrame(self.samples())


Dataset.to_dataframe = _dataset_to_dataframe

__all__ = [
    "ChannelPlanner",
    "Dataset",
    "DatasetError",
    "PlanResult",
    "Scene",
    "__version__",
    "load_dataset",
    "plan",
    "planner_params",
]
