"""Parameter sweeps of the comparison on a Dask cluster (dask.distributed, Debian's python3-distributed).

Every point of a parameter grid is one `dynchan bench comparison` run with those planner parameters
(`--param`), in its own folder out/<name=value,...>/; every data set x planner of it is one of that
bench's cells and one task. So a sweep writes the bench's files, skips the cells already complete
there (a sweep interrupted on a cluster resumes where it stopped), and its results equal those of
dynchan.bench (or `dynchan bench comparison --param ...`) run serially. The workers must see the
data folder and the output folder at the same paths (one machine, or a shared file system).
"""

import itertools
import os

from dynchan import _core
from dynchan._rows import dataframe
from dynchan.runs import read_cell

# The summary's figures a sweep row carries, besides the cell's parameters, data set and planner.
_NOT_FIGURES = ("seed",)


def grid_points(grid):
    """Every combination of a grid {name: [values]}, in the grid's order, as dicts."""
    if not isinstance(grid, dict) or not grid:
        raise ValueError("grid must be a non-empty dict of parameter name to a list of values")
    for name, values in grid.items():
        if not isinstance(values, (list, tuple)) or not values:
            raise ValueError(f"grid[{name!r}] must be a non-empty list of values")
    names = list(grid)
    return [dict(zip(names, combo)) for combo in itertools.product(*(grid[n] for n in names))]


def point_folder(point):
    """The folder of a grid point under the sweep's output: name=value pairs joined by commas."""
    return ",".join(f"{k}={v!r}" for k, v in point.items())


def _bench_options(point, datasets, planners, options):
    return dict(options, datasets=list(datasets), planners=list(planners), params=dict(point))


def run_sweep_cell(bench_options, cell, out, jobs):
    """One task: the bench cell `cell` of the grid point's configuration, unless already complete in out.
    Runs on a worker; returns (ran, wall time s)."""
    config = _core.Bench("comparison", **bench_options)
    if config.cell_complete(tuple(cell), out):
        return False, 0.0
    return True, config.run_cell(tuple(cell), out, jobs)


def _figures(summary):
    return {k: v for k, v in summary.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and k not in _NOT_FIGURES}


class SweepResult(list):
    """One row per cell (a list of dicts): the grid point's parameters by name, dataset, planner,
    the summary's figures (success_rate, collision_rate, ...), ran (False when it was complete
    already) and out (the grid point's bench folder)."""

    def to_dataframe(self):
        return dataframe(list(self))


def sweep(grid, datasets, planners, client=None, *, out="out/sweep", data_dir=None, trials="paper",
          start_stride=None, seed=1, quick=False, jobs=1, n_workers=None):
    """Runs every cell of grid x datasets x planners as one task on a dask.distributed client.

    grid is {parameter name: [values]} (dynchan.planner_params(), or any built-in planner's
    parameters: a planner without one of them is a ValueError); datasets names comparison sets
    under data_dir (default $DYNCHAN_DATA); the bench's options (trials, start_stride, seed, quick)
    apply to every point. client is a dask.distributed.Client, a scheduler address, or None for a
    LocalCluster of n_workers processes (closed at the end). jobs is threads per cell. Returns a
    SweepResult (a DataFrame with .to_dataframe() where pandas is installed).
    """
    from dask import distributed

    points = grid_points(grid)
    # Named in full here, so that a worker elsewhere (another folder, no $DYNCHAN_DATA) finds the same files.
    data_dir = os.fspath(data_dir) if data_dir is not None else os.environ.get("DYNCHAN_DATA", "")
    data_dir = os.path.abspath(data_dir) if data_dir else None
    out = os.path.abspath(os.fspath(out))
    options = dict(data_dir=data_dir, trials=trials, start_stride=start_stride, seed=seed, quick=quick)
    tasks = []  # (point, bench options, cell, folder)
    for point in points:
        bench_options = _bench_options(point, datasets, planners, options)
        config = _core.Bench("comparison", **bench_options)  # every mistake is found before anything runs
        folder = os.path.join(out, point_folder(point))
        config.write_manifest(folder, f"dynchan.sweep point {point_folder(point)}")
        tasks += [(point, bench_options, cell, folder) for cell in config.cells()]

    own_cluster = None
    if client is None:
        own_cluster = distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True)
        client = distributed.Client(own_cluster)
    elif isinstance(client, str):
        client = distributed.Client(client)
    try:
        futures = [client.submit(run_sweep_cell, o, list(cell), folder, jobs, pure=False) for _, o, cell, folder in tasks]
        done = client.gather(futures)
    finally:
        if own_cluster is not None:
            client.close()
            own_cluster.close()

    rows = SweepResult()
    written = set()
    for (point, bench_options, cell, folder), (ran, _) in zip(tasks, done):
        config = _core.Bench("comparison", **bench_options)
        if folder not in written:
            config.write_aggregates(folder)
            written.add(folder)
        summary, _ = read_cell(config, tuple(cell), folder)
        rows.append({**point, "dataset": cell[1], "planner": cell[2], **_figures(summary), "ran": ran, "out": folder})
    return rows
