#!/usr/bin/python3
"""A horizon_s x k_threat_s sweep of the Dynamic Channel planner on the five ETH/UCY sets, on a Dask
cluster, and a plot of the success rate against the two parameters.

    PYTHONPATH=build/python /usr/bin/python3 examples/sweep.py --data-dir ../shared/datasets \\
        --trials 20 --out out/sweep [--scheduler tcp://host:8786] [--workers 2]

Each grid point is a `dynchan bench comparison --param horizon_s=H --param k_threat_s=K` run in
OUT/horizon_s=H,k_threat_s=K/; rerunning resumes (finished cells are skipped). Writes OUT/sweep.csv
(one row per cell) and OUT/sweep.png / .svg (success rate per data set, one line per k_threat_s).
"""

import argparse
import csv
import os

import dynchan

HORIZONS_S = [2.0, 4.0, 8.0, 16.0]
K_THREATS_S = [0.0, 0.4, 0.8]
SETS = ["eth_hotel", "eth_univ", "ucy_univ", "ucy_zara01", "ucy_zara02"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=os.environ.get("DYNCHAN_DATA"), help="folder of the five sets (default $DYNCHAN_DATA)")
    parser.add_argument("--out", default="out/sweep", help="output folder")
    parser.add_argument("--trials", default="paper", help="'paper' or N trials per set and grid point")
    parser.add_argument("--scheduler", help="a dask.distributed scheduler address (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes")
    args = parser.parse_args()
    trials = args.trials if args.trials == "paper" else int(args.trials)

    client = args.scheduler
    if client is None:
        from dask import distributed
        client = distributed.Client(distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1))
    grid = {"horizon_s": HORIZONS_S, "k_threat_s": K_THREATS_S}
    rows = dynchan.sweep(grid, SETS, ["dc"], client, out=args.out, data_dir=args.data_dir, trials=trials)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "sweep.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, args.out)
    print(f"{len(rows)} cells ({sum(r['ran'] for r in rows)} run now) in {args.out}: sweep.csv, sweep.png, sweep.svg")


def plot(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(SETS), figsize=(3.2 * len(SETS), 3.2), sharey=True)
    for ax, name in zip(axes, SETS):
        for k in K_THREATS_S:
            points = sorted((r["horizon_s"], r["success_rate"]) for r in rows if r["dataset"] == name and r["k_threat_s"] == k)
            ax.plot([h for h, _ in points], [s for _, s in points], marker="o", label=f"k_threat_s = {k:g} s")
        ax.set_xscale("log", base=2)
        ax.set_title(name)
        ax.set_xlabel("horizon_s (s)")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("success rate")
    axes[-1].legend(fontsize="small")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"sweep.{ext}"))


if __name__ == "__main__":
    main()
