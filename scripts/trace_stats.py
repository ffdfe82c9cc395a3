#!/usr/bin/env python3
"""Figures read from `dynchan sim --trace` files, as docs/design.md quotes them.

  prediction-error T.jsonl ...   the constant-velocity prediction's error after --ahead-s (2 s), by
                                 the pedestrian's observed speed: each pedestrian given to the
                                 planner at a crowd time, against where it was given --ahead-s later
  goal-approach C.csv T.jsonl    the successful trials' time from their first cycle within --radius-m
                                 (2 m) of the goal to their end, and the trials that took more than
                                 --long-s (5 s) of it

  time-budget C.csv T.jsonl       where the successful trials' time went, cycle by cycle: near the
                                 goal (within --radius-m), standing (below --stop-mps) on a planned
                                 wait or in an evasion, moving in an evasion, slow (below --slow-mps),
                                 cruising; with --oracle O.csv (dynchan sim --planner oracle, the same
                                 trials), over the trials both succeed in, the time beyond the
                                 oracle's and how much of it the trials over --tail (1.5) times the
                                 oracle's hold

Usage: scripts/trace_stats.py prediction-error TRACE... [--ahead-s 2]
       scripts/trace_stats.py goal-approach TRIALS.csv TRACE [--radius-m 2] [--long-s 5]
       scripts/trace_stats.py time-budget TRIALS.csv TRACE [--oracle ORACLE.csv] [--radius-m 2]
                              [--stop-mps 0.1] [--slow-mps 0.8] [--tail 1.5]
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


def trial_rows(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        need = {"trial", "outcome", "travel_time_s", "goal_x", "goal_y"}
        if not need <= set(reader.fieldnames or []):
            raise BadInput(f"{path}: not a trial CSV of dynchan sim (no {', '.join(sorted(need))})")
        return {r["trial"]: r for r in reader}


def trial_cycles(args, trials):
    """The trace's cycles, each with its trial's key and CSV row."""
    for d in cycles(args.trace):
        k = str(d["trial"])
        r = trials.get(k)
        if r is None:
            raise BadInput(f"{args.trace}: trial {k} is not in {args.trials}")
        yield k, r, d


def goal_approach(args):
    trials = trial_rows(args.trials)
    first = {}
    for k, r, d in trial_cycles(args, trials):
        if k in first:
            continue
        if math.hypot(d["robot"]["x"] - float(r["goal_x"]), d["robot"]["y"] - float(r["goal_y"])) < args.radius_m:
            first[k] = d["time_s"]
    spans = [float(r["travel_time_s"]) - first[k] for k, r in trials.items() if r["outcome"] == "success" and k in first]
    long = [s for s in spans if s > args.long_s]
    print(f"{len(spans)} successful trials came within {args.radius_m:g} m of the goal; "
          f"{len(long)} took more than {args.long_s:g} s from there, {sum(long):.0f} s in all")


BUDGET = ["near the goal", "standing: planned wait", "standing: evasion", "moving: evasion", "slow", "cruising"]


def budget_class(d, goal, args):
    r = d["robot"]
    evading = str(d.get("status", "")).startswith("evade")
    if math.hypot(r["x"] - goal[0], r["y"] - goal[1]) < args.radius_m:
        return "near the goal"
    if r["speed_mps"] < args.stop_mps:
        return "standing: evasion" if evading else "standing: planned wait"
    if evading:
        return "moving: evasion"
    return "slow" if r["speed_mps"] < args.slow_mps else "cruising"


def time_budget(args):
    trials = trial_rows(args.trials)
    oracle = trial_rows(args.oracle) if args.oracle else None
    if oracle is not None and set(oracle) != set(trials):
        raise BadInput(f"{args.oracle}: not the same trials as {args.trials}")
    counted = {k for k, r in trials.items()
               if r["outcome"] == "success" and (oracle is None or oracle[k]["outcome"] == "success")}
    # Each cycle lasts until the next one of its trial; a trial's last until its travel time.
    spent = {c: 0.0 for c in BUDGET}
    last = {}
    for k, r, d in trial_cycles(args, trials):
        if k not in counted:
            continue
        if k in last:
            prev_t, prev_class = last[k]
            spent[prev_class] += d["time_s"] - prev_t
        last[k] = (d["time_s"], budget_class(d, (float(r["goal_x"]), float(r["goal_y"])), args))
    for k, (t, c) in last.items():
        spent[c] += max(0.0, float(trials[k]["travel_time_s"]) - t)
    total = sum(spent.values())
    who = "successful trials" if oracle is None else "trials both succeed in"
    print(f"{len(counted)} {who}, {total:.0f} s of travel")
    for c in BUDGET:
        print(f"  {c}: {spent[c]:.0f} s ({100 * spent[c] / max(total, 1e-9):.0f}%)")
    if oracle is not None and counted:
        ratio = {k: float(trials[k]["travel_time_s"]) / float(oracle[k]["travel_time_s"]) for k in counted}
        extra = {k: float(trials[k]["travel_time_s"]) - float(oracle[k]["travel_time_s"]) for k in counted}
        tail = [k for k in counted if ratio[k] > args.tail]
        print(f"  the oracle's: {sum(float(oracle[k]['travel_time_s']) for k in counted):.0f} s; "
              f"travel over the oracle's: mean {sum(ratio.values()) / len(ratio):.2f}, "
              f"median {sorted(ratio.values())[len(ratio) // 2]:.2f}")
        print(f"  {len(tail)} trials over {args.tail:g} times the oracle's hold {sum(extra[k] for k in tail):.0f} s "
              f"of the {sum(extra.values()):.0f} s beyond it; the mean without them: "
              f"{sum(ratio[k] for k in counted if k not in tail) / max(1, len(counted) - len(tail)):.2f}")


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
    b = sub.add_parser("time-budget")
    b.add_argument("trials")
    b.add_argument("trace")
    b.add_argument("--oracle")
    b.add_argument("--radius-m", type=float, default=2.0)
    b.add_argument("--stop-mps", type=float, default=0.1)
    b.add_argument("--slow-mps", type=float, default=0.8)
    b.add_argument("--tail", type=float, default=1.5)
    args = ap.parse_args()
    run = {"prediction-error": prediction_error, "goal-approach": goal_approach, "time-budget": time_budget}
    try:
        run[args.what](args)
    except (OSError, BadInput) as e:
        print(f"trace_stats: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
