#!/usr/bin/env python3
"""Tallies who closed in at each collision of dynchan trial CSVs.

A collision's reason in a trial CSV (`dynchan sim --out`, or a `dynchan bench` cell) reads
"pedestrian ID within D m; closing speed: robot R m/s, pedestrian P m/s": R and P are the speeds
at which each moved towards the other at the moment of the collision. A replayed crowd does not
see the robot, so some collisions are a pedestrian walking into a robot that stands or turns away.

    scripts/collision_breakdown.py trials.csv [more.csv ...]
    scripts/collision_breakdown.py BENCH_OUT/comparison        # every <data set>/<planner>.csv below

Prints a Markdown table, one row per file, each column a share of all trials of that file:
  at start  the collision is at the first instant (a pedestrian within range as the trial begins);
  robot     only the robot closed in faster than --closing-mps;
  pedestrian only the pedestrian did;
  both      both did;
  neither   neither did (side by side, or both slower than --closing-mps).
Then, for CSVs with the collision taxonomy (the collision_class column), a second table: the
collisions of each class (start_blocked, appeared, early, prediction, avoidable; defined in
include/dynchan/trials/collision_class.hpp) and how many were passive (the robot slower than 0.1 m/s),
as counts, and the success rate over the trials that are not start_blocked.
Standard library only. Bad input: one line on stderr and exit code 2.
"""
import argparse
import csv
import math
import re
import sys
from pathlib import Path

REASON = re.compile(r"closing speed: robot (-?\d+(?:\.\d+)?) m/s, pedestrian (-?\d+(?:\.\d+)?) m/s")
COLUMNS = ("at start", "robot", "pedestrian", "both", "neither")
CLASSES = ("start_blocked", "appeared", "early", "prediction", "avoidable")


class BadInput(Exception):
    pass


def csv_files(paths):
    files = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(p.glob("*/*.csv")) or sorted(p.glob("*.csv"))
            if not found:
                raise BadInput(f"{p}: no trial CSV files in this folder or its sub-folders")
            files.extend(found)
        elif p.is_file():
            files.append(p)
        else:
            raise BadInput(f"{p}: no such file or folder")
    return files


def tally(path, closing_mps):
    counts = dict.fromkeys(COLUMNS, 0)
    classes = None  # per class, "passive" and "success"; None without the taxonomy's columns
    trials = collisions = 0
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = csv.DictReader(f)
            missing = {"outcome", "travel_time_s", "reason"} - set(rows.fieldnames or ())
            if missing:
                raise BadInput(f"{path}: not a trial CSV (no column {', '.join(sorted(missing))})")
            if "collision_class" in (rows.fieldnames or ()):
                classes = dict.fromkeys(CLASSES + ("passive", "success"), 0)
            for line, row in enumerate(rows, start=2):
                trials += 1
                if classes is not None:
                    classes["success"] += row["outcome"] == "success"
                    k = row["collision_class"] or ""
                    if k and k not in classes:
                        raise BadInput(f"{path}:{line}: unknown collision class '{k}'")
                    if k:
                        classes[k] += 1
                        classes["passive"] += row.get("passive") == "true"
                if row["outcome"] != "collision":
                    continue
                collisions += 1
                try:
                    at_start = float(row["travel_time_s"]) == 0.0
                except ValueError:
                    raise BadInput(f"{path}:{line}: travel_time_s is not a number") from None
                if at_start:
                    counts["at start"] += 1
                    continue
                m = REASON.search(row["reason"] or "")
                if not m:
                    raise BadInput(f"{path}:{line}: the collision's reason gives no closing speeds "
                                   "(a CSV of a dynchan older than this script?)")
                robot, pedestrian = (float(m.group(1)) > closing_mps, float(m.group(2)) > closing_mps)
                key = "both" if robot and pedestrian else "robot" if robot else "pedestrian" if pedestrian else "neither"
                counts[key] += 1
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"{path}: cannot read it: {e}") from None
    if trials == 0:
        raise BadInput(f"{path}: no trials in it")
    return trials, collisions, counts, classes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="+", help="trial CSV files, or folders holding <group>/<planner>.csv")
    ap.add_argument("--closing-mps", type=float, default=0.3,
                    help="closing faster than this counts as closing in (m/s; default 0.3)")
    args = ap.parse_args()
    try:
        if not (math.isfinite(args.closing_mps) and args.closing_mps >= 0.0):
            raise BadInput("--closing-mps must be a finite number >= 0")
        files = csv_files(args.paths)
        results = [(p, *tally(p, args.closing_mps)) for p in files]
    except BadInput as e:
        print(f"collision_breakdown: {e}", file=sys.stderr)
        return 2
    print(f"Share of all trials; closing in: faster than {args.closing_mps:g} m/s towards the other.\n")
    print("| file | trials | collision | " + " | ".join(COLUMNS) + " |")
    print("|---|---|---|" + "---|" * len(COLUMNS))
    for path, trials, collisions, counts, _ in results:
        shares = " | ".join(f"{100.0 * counts[c] / trials:.1f}%" for c in COLUMNS)
        print(f"| {file_name(path)} | {trials} | {100.0 * collisions / trials:.1f}% | {shares} |")
    classified = [r for r in results if r[4] is not None]
    if classified:
        print("\nCollision classes (counts; passive: the robot slower than 0.1 m/s at the hit).\n")
        print("| file | trials | collisions | " + " | ".join(CLASSES) + " | passive | success (not start_blocked) |")
        print("|---|---|---|" + "---|" * (len(CLASSES) + 2))
        for path, trials, collisions, _, classes in classified:
            playable = trials - classes["start_blocked"]
            rate = f"{100.0 * classes['success'] / playable:.1f}%" if playable else "–"
            counts = " | ".join(str(classes[c]) for c in CLASSES)
            print(f"| {file_name(path)} | {trials} | {collisions} | {counts} | {classes['passive']} | {rate} |")
    return 0


def file_name(path):
    return f"{path.parent.name}/{path.stem}" if path.parent.name else path.stem


if __name__ == "__main__":
    sys.exit(main())
