"""run_trials and bench: `dynchan sim` and `dynchan bench` from Python, returning the per-trial rows."""

import os
import re

from dynchan import _core
from dynchan._rows import csv_rows, dataframe, write_atomically


class Trials:
    """The trials of one run: rows (one dict per trial, the columns of trials.csv), summary (summary.json)."""

    def __init__(self, csv, summary):
        self.csv = csv
        self.rows = csv_rows(csv)
        self.summary = summary

    def to_dataframe(self):
        """rows as a pandas DataFrame (needs python3-pandas)."""
        return dataframe(self.rows)

    def __len__(self):
        return len(self.rows)

    def __repr__(self):
        s = self.summary
        return f"<dynchan.Trials {s['dataset']}, {s['planner']}: {s['trials']} trials, success {s['success_rate']:.3f}>"


def run_trials(data=None, *, planner="dc", params=None, trials="paper", start_interval_s=3.0, sensor_range_m=None,
               control_hz=10.0, synthetic=False, seed=1, jobs=1, data_dir=None, format="auto", fps=None,
               homography=None, out=None, summary=None):
    """The trials of `dynchan sim`, with its options as keywords.

    data is a data set (a folder, a file, or a name under data_dir, default $DYNCHAN_DATA), or
    synthetic=True for the observability experiment's crowd (then trials=N is needed). trials is
    "paper" (the whole schedule) or N (the first N); params override the planner's parameters by
    name. jobs threads give the results of one. out and summary, when given, are written (atomically)
    as `dynchan sim --out --summary` writes them. Returns Trials; ValueError (or FileNotFoundError,
    dynchan.DatasetError) with the CLI's message for bad options.
    """
    setup = _core.TrialSetup(data, data_dir=data_dir, format=format, fps=fps, homography=homography,
                             synthetic=synthetic, trials=trials, start_interval_s=start_interval_s,
                             sensor_range_m=sensor_range_m, control_hz=control_hz, seed=seed)
    done = setup.run(planner, params, jobs)
    result = Trials(done["csv"], done["summary"])
    if out is not None:
        write_atomically(out, result.csv)
    if summary is not None:
        import json
        write_atomically(summary, json.dumps(result.summary, indent=2) + "\n")
    return result


class BenchRun:
    """A bench run's output folder and what it holds: cells (one dict per cell: experiment, group,
    planner, summary, ran) and rows (every trial of the comparison and observability cells, and
    every timed call of the scaling cells, each with its cell's experiment, group and planner)."""

    def __init__(self, out, cells, aggregates):
        self.out = out
        self.cells = cells
        self.aggregates = aggregates

    @property
    def rows(self):
        rows = []
        for c in self.cells:
            for r in c["rows"]:
                rows.append({"experiment": c["experiment"], "group": c["group"], "planner": c["planner"], **r})
        return rows

    def to_dataframe(self):
        return dataframe(self.rows)

    def __repr__(self):
        ran = sum(c["ran"] for c in self.cells)
        return f"<dynchan.BenchRun {self.out}: {len(self.cells)} cells, {ran} run>"


_SHARD = re.compile(r"^([0-9]+)/([0-9]+)$")


def read_cell(config, cell, out):
    """A finished cell's summary and rows from its files under out."""
    import json
    csv_path, summary_path = config.cell_files(cell)
    with open(os.path.join(out, summary_path)) as f:
        summary = json.load(f)
    with open(os.path.join(out, csv_path)) as f:
        rows = csv_rows(f.read())
    return summary, rows


def bench(which="paper", *, data_dir=None, out=None, jobs=1, planners=None, params=None, datasets=None,
          quick=False, shard=None, trials="paper", start_stride=None, observability_trials=None, seed=1):
    """`dynchan bench WHICH` (paper, comparison, observability or scaling) with its options as keywords.

    Writes the same output folder (default out/bench, with quick out/bench-quick): manifest.json,
    every cell's CSV and summary JSON, and the aggregates; a cell already complete there with the
    same parameters is skipped, as the CLI skips it. datasets limits the comparison to some of the
    five sets; params override the planners' parameters by name (`--param`). The figures and the
    report are `dynchan bench report --out OUT`'s. Returns a BenchRun.
    """
    config = _core.Bench(which, data_dir=data_dir, datasets=datasets, planners=planners, params=params, quick=quick,
                         trials=trials, start_stride=start_stride, observability_trials=observability_trials, seed=seed)
    k, n = 1, 1
    if shard is not None:
        m = _SHARD.match(str(shard))
        if not m or not (1 <= int(m.group(1)) <= int(m.group(2)) <= 1000000):
            raise ValueError(f"shard must be K/N with 1 <= K <= N <= 1000000, got '{shard}'")
        k, n = int(m.group(1)), int(m.group(2))
    if not (isinstance(jobs, int) and 1 <= jobs <= 256):
        raise ValueError("jobs must be between 1 and 256")
    out = os.fspath(out) if out is not None else ("out/bench-quick" if quick else "out/bench")
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out '{out}' is not a folder")
    config.write_manifest(out, f"dynchan.bench({which!r})")
    cells = []
    for cell in config.cells(k, n):
        ran = not config.cell_complete(cell, out)
        if ran:
            config.run_cell(cell, out, jobs)
        summary, rows = read_cell(config, cell, out)
        cells.append({"experiment": cell[0], "group": cell[1], "planner": cell[2], "summary": summary, "rows": rows,
                      "ran": ran})
    return BenchRun(out, cells, config.write_aggregates(out))
