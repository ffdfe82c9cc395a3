#!/usr/bin/python3
"""Figures of `dynchan bench` from its aggregate JSON, and a checker of its output folder.

    /usr/bin/python3 scripts/plot_results.py OUT_DIR --figures FIG_DIR   # PNG and SVG per experiment
    /usr/bin/python3 scripts/plot_results.py OUT_DIR --check             # outputs exist and are well formed

Run it with Debian's /usr/bin/python3 (python3-matplotlib); `--check` needs only the standard library.
Figures follow the paper: bars with one standard deviation per data set and planner (success rate,
travel time, planning time, pedestrians per frame); curves against the sensor range; planning time
against crowd size on log-log axes. Beyond the paper, `outcomes`: stacked bars of every comparison
trial by outcome class (success, the collision classes of include/dynchan/trials/collision_class.hpp,
timeout, error).
"""
import argparse
import csv
import json
import math
import os
import sys

EXPERIMENTS = ("comparison", "observability", "scaling")
PLANNER_COLOURS = {"dc": "#2ca02c", "gvo": "#1f77b4", "wait-and-go": "#d62728", "dc-static": "#98df8a",
                   "orca": "#9467bd", "social-force": "#ff7f0e", "oracle": "#7f7f7f"}
TRIAL_COLUMNS = ("trial", "outcome", "travel_time_s", "plan_time_mean_us", "peds_mean", "collision_class")
# The collision classes of include/dynchan/trials/collision_class.hpp, in their order of precedence.
COLLISION_CLASSES = ("start_blocked", "appeared", "early", "prediction", "avoidable")
SCALING_COLUMNS = ("n", "scene", "repeat", "ok", "decide_time_us")


def load(out_dir, name):
    path = os.path.join(out_dir, name + ".json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def colour(planner, k):
    return PLANNER_COLOURS.get(planner, "C%d" % (k % 10))


def cell(agg, group, planner):
    for c in agg["cells"]:
        if c.get("group") == group and c.get("planner") == planner:
            return c
    return None


def range_group(r):
    return "range_inf" if r is None else "range_%sm" % ("%g" % r)


def save(fig, fig_dir, name):
    os.makedirs(fig_dir, exist_ok=True)
    for ext in ("png", "svg"):
        # Write beside and rename: a half-written figure never replaces a good one.
        path = os.path.join(fig_dir, "%s.%s" % (name, ext))
        tmp = path + ".tmp." + ext
        fig.savefig(tmp, dpi=130, bbox_inches="tight", format=ext)
        os.replace(tmp, path)


def plot_comparison(plt, agg, fig_dir):
    datasets = agg["config"]["datasets"]
    planners = agg["config"]["planners"]
    panels = [("Success rate (%)", "success_rate", None, 100.0),
              ("Travel time (s)", "travel_time_mean_s", "travel_time_std_s", 1.0),
              ("Planning time per frame (ms)", "plan_time_mean_us", "plan_time_std_us", 1e-3),
              ("Pedestrians per frame", "peds_per_frame_mean", "peds_per_frame_std", 1.0)]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    width = 0.8 / max(1, len(planners))
    for ax, (title, key, std_key, scale) in zip(axes.flat, panels):
        for k, p in enumerate(planners):
            xs, ys, es = [], [], []
            for i, d in enumerate(datasets):
                c = cell(agg, d, p)
                if c is None:
                    continue
                xs.append(i + (k - (len(planners) - 1) / 2) * width)
                ys.append(c.get(key, 0.0) * scale)
                es.append(c.get(std_key, 0.0) * scale if std_key else 0.0)
            # A rate or a time is never negative: the lower whisker stops at zero.
            err = [[min(y, e) for y, e in zip(ys, es)], es] if std_key else None
            ax.bar(xs, ys, width, yerr=err, capsize=3, label=p, color=colour(p, k), edgecolor="black", linewidth=0.5)
        ax.set_xticks(range(len(datasets)))
        ax.set_xticklabels(datasets, rotation=15)
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
    axes.flat[0].legend(loc="best", fontsize=9)
    fig.suptitle("Comparison on real crowds (ETH/UCY)")
    fig.tight_layout()
    save(fig, fig_dir, "comparison")


# Outcome classes of a trial as stacked (bottom to top), with their colours.
OUTCOMES = (("success", "#2ca02c"), ("start_blocked", "#7f7f7f"), ("appeared", "#bcbd22"), ("early", "#17becf"),
            ("prediction", "#9467bd"), ("avoidable", "#d62728"), ("timeout", "#ff7f0e"), ("error", "#000000"))


def outcome_shares(c):
    """Share of the cell's trials (%) in each outcome class, in OUTCOMES' order."""
    trials = c.get("trials", 0) or 1
    classes = c.get("collision_classes", {})
    shares = {"success": c.get("success_rate", 0.0) * 100.0, "timeout": c.get("timeout_rate", 0.0) * 100.0,
              "error": c.get("error_rate", 0.0) * 100.0}
    for k in COLLISION_CLASSES:
        shares[k] = classes.get(k, 0) * 100.0 / trials
    return [shares[name] for name, _ in OUTCOMES]


def plot_outcomes(plt, agg, fig_dir):
    """Stacked bars: every trial of each data set and planner by outcome class."""
    datasets = agg["config"]["datasets"]
    planners = agg["config"]["planners"]
    fig, ax = plt.subplots(figsize=(max(8.0, 1.1 * len(datasets) * len(planners) + 2), 5.5))
    xs, labels, stacks = [], [], []
    for i, d in enumerate(datasets):
        first = i * (len(planners) + 1)
        for k, p in enumerate(planners):
            c = cell(agg, d, p)
            if c is None:
                continue
            xs.append(first + k)
            labels.append(p)
            stacks.append(outcome_shares(c))
        # The data set's name under its group of bars.
        ax.text(first + (len(planners) - 1) / 2, -0.2, d, transform=ax.get_xaxis_transform(), ha="center", fontsize=10)
    bottom = [0.0] * len(xs)
    for j, (name, col) in enumerate(OUTCOMES):
        heights = [st[j] for st in stacks]
        ax.bar(xs, heights, 0.8, bottom=bottom, label=name, color=col, edgecolor="black", linewidth=0.4)
        bottom = [b + h for b, h in zip(bottom, heights)]
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, fontsize=8, rotation=45, ha="right")
    ax.set_ylabel("share of trials (%)")
    ax.set_ylim(0, 100)
    ax.set_title("Outcome of every trial: success, each collision class, timeout, error")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save(fig, fig_dir, "outcomes")


def plot_observability(plt, agg, fig_dir):
    ranges = agg["config"]["ranges_m"]
    planners = agg["config"]["planners"]
    finite = [r for r in ranges if r is not None]
    unlimited_x = (max(finite) * 1.2 + 5) if finite else 1.0
    xs_all = [unlimited_x if r is None else r for r in ranges]
    panels = [("Success rate (%)", "success_rate", None, 100.0),
              ("Travel time (s)", "travel_time_mean_s", "travel_time_std_s", 1.0),
              ("Planning time per frame (ms)", "plan_time_mean_us", "plan_time_std_us", 1e-3),
              ("Pedestrians seen per frame", "peds_per_frame_mean", "peds_per_frame_std", 1.0)]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    for ax, (title, key, std_key, scale) in zip(axes.flat, panels):
        for k, p in enumerate(planners):
            xs, ys, es = [], [], []
            for x, r in zip(xs_all, ranges):
                c = cell(agg, range_group(r), p)
                if c is None:
                    continue
                xs.append(x)
                ys.append(c.get(key, 0.0) * scale)
                es.append(c.get(std_key, 0.0) * scale if std_key else 0.0)
            err = [[min(y, e) for y, e in zip(ys, es)], es] if std_key else None
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=p, color=colour(p, k))
        ax.set_xticks(xs_all)
        ax.set_xticklabels(["inf" if r is None else "%g" % r for r in ranges], fontsize=8)
        ax.set_xlabel("sensor range (m)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes.flat[0].legend(loc="best", fontsize=9)
    fig.suptitle("Observability: synthetic crowd, limited sensor range")
    fig.tight_layout()
    save(fig, fig_dir, "observability")


def plot_scaling(plt, agg, fig_dir):
    sizes = agg["config"]["sizes"]
    planners = agg["config"]["planners"]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for k, p in enumerate(planners):
        xs, ys, lo, hi = [], [], [], []
        for n in sizes:
            c = cell(agg, "n_%d" % n, p)
            if c is None:
                continue
            m = c["decide_time_mean_us"] / 1000.0
            s = c["decide_time_std_us"] / 1000.0
            xs.append(n)
            ys.append(m)
            lo.append(0.0)  # mean + one std upwards: a log axis has no room for mean - std near zero
            hi.append(s)
        ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=p, color=colour(p, k))
    for hz, style in ((100, ":"), (50, "--"), (10, "-.")):
        ax.axhline(1000.0 / hz, color="grey", linestyle=style, linewidth=1)
        ax.text(sizes[0] if sizes else 1, 1000.0 / hz * 1.08, "%d Hz" % hz, color="grey", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("pedestrians in the scene")
    ax.set_ylabel("planning time per cycle (ms)")
    ax.set_title("Scaling: random crowds of %g pedestrians/m² (whiskers: +1 std)" % agg["config"]["density_per_m2"])
    ax.grid(which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    fig.tight_layout()
    save(fig, fig_dir, "scaling")


def plot(out_dir, fig_dir):
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "dynchan"  # reproducible SVG ids
    import matplotlib.pyplot as plt
    made = []
    for name, fn in (("comparison", plot_comparison), ("observability", plot_observability), ("scaling", plot_scaling)):
        agg = load(out_dir, name)
        if agg is None or not agg["cells"]:
            continue
        fn(plt, agg, fig_dir)
        plt.close("all")
        made.append(name)
        if name == "comparison":
            plot_outcomes(plt, agg, fig_dir)
            plt.close("all")
            made.append("outcomes")
    print("plot_results: wrote %s to %s" % (", ".join(made) or "nothing", fig_dir))
    return 0


def finite_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_classes(cell_id, summary, rows):
    """Every collision and only a collision has a class; the summary counts them."""
    problems = []
    counts = dict.fromkeys(COLLISION_CLASSES, 0)
    for r in rows:
        k = r.get("collision_class", "")
        if (r["outcome"] == "collision") != (k != ""):
            problems.append("%s: trial %s: outcome %s with collision class '%s'" % (cell_id, r["trial"], r["outcome"], k))
        elif k and k not in counts:
            problems.append("%s: trial %s: unknown collision class '%s'" % (cell_id, r["trial"], k))
        elif k:
            counts[k] += 1
    if summary.get("collision_classes") != counts:
        problems.append("%s: summary's collision_classes %s, CSV %s" % (cell_id, summary.get("collision_classes"), counts))
    return problems


def fnv1a64(data):
    """The FNV-1a 64-bit hash of bytes as 16 hex digits, as dynchan bench records it (csv_file)."""
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h


def read_json(path, problems):
    """The JSON document in path, or None with the problem (naming the file) added."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        problems.append("%s: not a JSON file this version writes (%s)" % (path, e))
        return None


def read_csv(path, problems):
    """The CSV rows in path as dicts, or None with the problem (naming the file) added."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        problems.append("%s: not a CSV file this version writes (%s)" % (path, e))
        return None


def check(out_dir):
    """Every cell of the manifest has a CSV and a summary; every aggregate is complete and sane.
    Every bad file is reported by name; none stops the check."""
    problems = []
    manifest_path = os.path.join(out_dir, "manifest.json")
    if not os.path.exists(manifest_path):
        print("check: no %s" % manifest_path)
        return 1
    manifest = read_json(manifest_path, problems)
    if not isinstance(manifest, dict) or not isinstance(manifest.get("cells"), list) or "config" not in manifest:
        problems.append("%s: not a bench manifest" % manifest_path)
        for p in dict.fromkeys(problems):
            print("check: " + p)
        return 1
    for c in manifest["cells"]:
        base = os.path.join(out_dir, c["experiment"], c["group"], c["planner"])
        if not os.path.exists(base + ".csv") or not os.path.exists(base + ".json"):
            problems.append("%s: missing files" % c["id"])
            continue
        s = read_json(base + ".json", problems)
        if not isinstance(s, dict):
            if s is not None:
                problems.append("%s.json: not a cell summary" % base)
            continue
        if s.get("cell_params") != c["params"]:
            problems.append("%s: summary made with other parameters" % c["id"])
        if "provenance" not in s or "seed" not in s:
            problems.append("%s: no provenance or seed" % c["id"])
        with open(base + ".csv", "rb") as f:
            data = f.read()
        record = s.get("csv_file") if isinstance(s.get("csv_file"), dict) else {}
        if record.get("bytes") != len(data) or record.get("fnv1a64") != fnv1a64(data):
            problems.append("%s.csv: not the CSV its summary records (%d bytes, hash %s; summary: %s bytes, hash %s)" %
                            (base, len(data), fnv1a64(data), record.get("bytes"), record.get("fnv1a64")))
            continue
        rows = read_csv(base + ".csv", problems)
        if rows is None:
            continue
        columns = SCALING_COLUMNS if c["experiment"] == "scaling" else TRIAL_COLUMNS
        if not rows:
            problems.append("%s: empty CSV" % c["id"])
        elif any(col not in rows[0] for col in columns):
            problems.append("%s: CSV lacks columns %s" % (c["id"], [col for col in columns if col not in rows[0]]))
        elif any("nan" in ",".join(r.values()).lower() for r in rows):
            problems.append("%s: NaN in CSV" % c["id"])
        if c["experiment"] == "scaling":
            if s.get("samples") != len(rows) or not finite_number(s.get("decide_time_mean_us")):
                problems.append("%s: summary does not match its CSV" % c["id"])
        else:
            if s.get("trials") != len(rows):
                problems.append("%s: %s trials in summary, %d rows" % (c["id"], s.get("trials"), len(rows)))
            rates = sum(s.get(k, float("nan")) for k in ("success_rate", "collision_rate", "timeout_rate", "error_rate"))
            if not abs(rates - 1.0) < 1e-9:
                problems.append("%s: outcome rates sum to %s" % (c["id"], rates))
            for k in ("travel_time_mean_s", "plan_time_mean_us", "peds_per_frame_mean"):
                if not finite_number(s.get(k)):
                    problems.append("%s: %s is not a finite number" % (c["id"], k))
            problems.extend(check_classes(c["id"], s, rows))
    experiments = [e for e in EXPERIMENTS if e in manifest["config"]]
    for e in experiments:
        path = os.path.join(out_dir, e + ".json")
        agg = read_json(path, problems) if os.path.exists(path) else None
        if agg is None:
            if not os.path.exists(path):
                problems.append("%s.json missing" % e)
        elif not isinstance(agg, dict) or not isinstance(agg.get("cells"), list):
            problems.append("%s: not an aggregate" % path)
        elif not agg.get("complete") or agg.get("missing"):
            problems.append("%s.json incomplete: %s" % (e, agg.get("missing")))
        elif len(agg["cells"]) != sum(1 for c in manifest["cells"] if c["experiment"] == e):
            problems.append("%s.json has %d cells" % (e, len(agg["cells"])))
    for p in problems:
        print("check: " + p)
    print("check: %s: %d cells, %d experiments, %s" % (out_dir, len(manifest["cells"]), len(experiments),
                                                       "ok" if not problems else "%d problem(s)" % len(problems)))
    return 1 if problems else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir", help="output folder of dynchan bench")
    parser.add_argument("--figures", help="folder for the PNG and SVG figures")
    parser.add_argument("--check", action="store_true", help="check the output folder instead of plotting")
    args = parser.parse_args()
    if args.check:
        return check(args.out_dir)
    return plot(args.out_dir, args.figures or os.path.join(args.out_dir, "results"))


if __name__ == "__main__":
    sys.exit(main())
