#!/usr/bin/env python3
"""Figures read from `dynchan sim --trace` files, as docs/design.md quotes them.

  prediction-error T.jsonl ...   the constant-velocity prediction's error after --ahead-s (2 s), by
                                 the pedestrian's observed speed: each pedestrian given to the
                                 planner at a crowd time, against where it was given --ahead-s later
  goal-approach C.csv T.jsonl    the successful trials' time from their first cycle within --radius-m
                                 (2 m) of the goal to their end, and the trials that took more than
                                 --long-s (5 s) of it

Usage: scripts/trace_stats.py prediction-error TRACE... [--ahead-s 2]
       scripts/trace_stats.py goal-approach TRIALS.csv TRACE [--radius-m 2] [--long-s 5]
"""
import argparse
import csv
import json
import math
import sys

SPEED_BINS = [(0.0, 0.1), (0.1, 0.3), (0.3, 0.6), (0.6, math.inf)]


class BadInput(Exception):
    pass


def cycles(path):
    with open(path) as f:
        for n, line in enumerate(f, 1):
            try:
                d = json.loads(line)
            except ValueError:
                raise BadInput(f"{path}:{n}: not a trace line (JSON)") from None
            if not isinstance(d, dict) or not {"trial", "time_s", "crowd_time_s", "robot", "pedestrians"} <= d.keys():
                raise BadInput(f"{path}:{n}: not a dynchan sim --trace line")
            if "end" not in d:
                yield d


def prediction_error(args):
    errors = {b: [] for b in SPEED_BINS}
    for path in args.traces:
        # The same crowd at the same instant is given to every trial that runs then: one record each.
        seen = {}
        for d in cycles(path):
            t = round(d["crowd_time_s"], 1)
            for p in d["pedestrians"]:
                seen[(p["id"], t)] = p
        for (pid, t), p in seen.items():
            q = seen.get((pid, round(t + args.ahead_s, 1)))
            if q is None:
                continue
            e = math.hypot(p["x"] + args.ahead_s * p["vx"] - q["x"], p["y"] + args.ahead_s * p["vy"] - q["y"])
            speed = math.hypot(p["vx"], p["vy"])
            for lo, hi in SPEED_BINS:
                if lo <= speed < hi:
                    errors[(lo, hi)].append(e)
    print(f"constant-velocity error after {args.ahead_s:g} s, by observed speed")
    for (lo, hi), v in errors.items():
        v.sort()
        if not v:
            continue
        n = len(v)
        print(f"  {lo:g} to {hi:g} m/s: {n} predictions, median {v[n // 2]:.2f} m, "
              f"90th percentile {v[int(0.9 * n)]:.2f} m")


def goal_approach(args):
    with open(args.trials, newline="") as f:
        reader = csv.DictReader(f)
        need = {"trial", "outcome", "travel_time_s", "goal_x", "goal_y"}
        if not need <= set(reader.fieldnames or []):
            raise BadInput(f"{args.trials}: not a trial CSV of dynchan sim (no {', '.join(sorted(need))})")
        trials = {r["trial"]: r for r in reader}
    first = {}
    for d in cycles(args.trace):
        k = str(d["trial"])
        r = trials.get(k)
        if r is None:
            raise BadInput(f"{args.trace}: trial {k} is not in {args.trials}")
        if k in first:
            continue
        if math.hypot(d["robot"]["x"] - float(r["goal_x"]), d["robot"]["y"] - float(r["goal_y"])) < args.radius_m:
            first[k] = d["time_s"]
    spans = [float(r["travel_time_s"]) - first[k] for k, r in trials.items() if r["outcome"] == "success" and k in first]
    long = [s for s in spans if s > args.long_s]
    print(f"{len(spans)} successful trials came within {args.radius_m:g} m of the goal; "
          f"{len(long)} took more than {args.long_s:g} s from there, {sum(long):.0f} s in all")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("prediction-error")
    p.add_argument("traces", nargs="+")
    p.add_argument("--ahead-s", type=float, default=2.0)
    g = sub.add_parser("goal-approach")
    g.add_argument("trials")
    g.add_argument("trace")
    g.add_argument("--radius-m", type=float, default=2.0)
    g.add_argument("--long-s", type=float, default=5.0)
    args = ap.parse_args()
    try:
        prediction_error(args) if args.what == "prediction-error" else goal_approach(args)
    except (OSError, BadInput) as e:
        print(f"trace_stats: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
