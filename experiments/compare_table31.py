#!/usr/bin/python3
"""Table 3.1's two parameter sets of the spring-damper line, compared on the same seeds.

Runs `swarm run experiments/thesis.argos --seed S` (k = 7 N/m, c = 1 N s/m) and the same with
experiments/thesis_k15.argos (k = 15 N/m, c = 1.5 N s/m) for every seed, reads each run's summary.json and
metrics.csv (docs/output.md), and writes

  docs/comparison.md               the command that produced it, a table per seed, mean / median / worst;
  docs/comparison_convergence.png  convergence time of the line per seed, both sets side by side;
  docs/comparison_overshoot.png    overshoot and rebound of the line spacing per seed;
  docs/comparison_spacing.png      the line's max spacing error over time: median, quartiles and worst seed.

If experiments/thesis_k15.argos does not exist, the second set's scenario is generated from thesis.argos by
replacing k="7" c="1" with k="15" c="1.5" (in a temporary file). The seed changes the foot-bots' random start
poses only; the eye-bots start at fixed places and their controller is the same in both sets.

Usage (from the repository root, after building):
  /usr/bin/python3 experiments/compare_table31.py [--swarm build/bin/swarm] [--seeds 1-20] [--out out/compare_table31]
Standard library and Debian's python3-matplotlib only.
"""
import argparse
import csv
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SETS = [
    ("k7", "k = 7, c = 1", "experiments/thesis.argos"),
    ("k15", "k = 15, c = 1.5", "experiments/thesis_k15.argos"),
]
LINE, CIRCLE = "sdl", "ebc"  # the groups (controller definition ids) of thesis.argos
SPACING_BAND = 0.10
ATTEMPTS = 3


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            seeds.extend(range(int(lo), int(hi) + 1))
        else:
            seeds.append(int(part))
    return seeds


def scenario_for(set_id, path, tmpdir):
    """The scenario file of a parameter set, and a note on where it came from."""
    full = os.path.join(REPO, path)
    if os.path.exists(full):
        return full, path
    with open(os.path.join(REPO, SETS[0][2])) as f:
        text = f.read()
    if text.count('k="7" c="1"') != 1:
        sys.exit(f"compare_table31: cannot derive {path}: {SETS[0][2]} has no single k=\"7\" c=\"1\"")
    generated = os.path.join(tmpdir, os.path.basename(path))
    with open(generated, "w") as f:
        f.write(text.replace('k="7" c="1"', 'k="15" c="1.5"'))
    return generated, f"{SETS[0][2]} with k=\"15\" c=\"1.5\" (generated; {path} did not exist)"


def run_one(swarm, scenario, seed, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    cmd = [swarm, "run", scenario, "--seed", str(seed), "--out", out_dir, "--quiet"]
    started = time.monotonic()
    with open(os.path.join(out_dir, "swarm.log"), "w") as log:
        code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    wall = time.monotonic() - started
    result = {"seed": seed, "exit": code, "wall": wall}
    try:
        with open(os.path.join(out_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return result
    line = summary.get("formation", {}).get(LINE, {})
    circle = summary.get("formation", {}).get(CIRCLE, {})
    result.update(
        convergence=line.get("convergence_time"),
        band_entry=line.get("band_entry_time"),
        overshoot=line.get("overshoot"),
        rebound=line.get("rebound"),
        final_spacing_error=line.get("max_spacing_error"),
        final_rms=line.get("rms_distance_to_line"),
        circle_convergence=circle.get("convergence_time"),
        collisions=summary.get("foot_bot_contacts", {}).get("collisions"),
        missed_commands=summary.get("messages", {}).get("missed_commands"),
        ticks=summary.get("ticks"),
        simulated_time=summary.get("simulated_time"),
        completed=summary.get("completed"),
    )
    # The line's max spacing error over time, for the spacing plot.
    series = []
    with open(os.path.join(out_dir, "metrics.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if row["group"] == LINE and row["metric"] == "max_spacing_error":
                series.append((float(row["time"]), float(row["value"])))
    result["spacing_series"] = series
    return result


def fmt(v, digits=2):
    if v is None:
        return "never"
    return f"{v:.{digits}f}"


def stats(values):
    """mean, median, worst (max) over the runs that have a value, and how many have none."""
    present = [v for v in values if v is not None]
    missing = len(values) - len(present)
    if not present:
        return None, None, None, missing
    return statistics.mean(present), statistics.median(present), max(present), missing


def git_state():
    """The commit the binaries were built from, as far as the work tree tells."""
    try:
        head = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "not under git"
    return f"commit {head}" + (" plus uncommitted changes" if dirty else "")


def write_markdown(path, command, sources, seeds, results, started, elapsed):
    k7, k15 = results["k7"], results["k15"]
    lines = []
    lines.append("# Table 3.1's parameter sets compared: k 7 / c 1 against k 15 / c 1.5")
    lines.append("")
    lines.append("Produced by (from the repository root):")
    lines.append("")
    lines.append("```sh")
    lines.append(command)
    lines.append("```")
    lines.append("")
    lines.append(f"{len(seeds)} seeds ({seeds[0]}..{seeds[-1]}), the same seeds for both sets; "
                 f"{started} UTC, {elapsed:.0f} s wall for {2 * len(seeds)} runs; sources {git_state()}.")
    lines.append("")
    for set_id, label, _ in SETS:
        lines.append(f"- **{set_id}** ({label}): `{sources[set_id]}`")
    lines.append("")
    lines.append("Each run is the thesis scenario (4 foot-bots from seeded random poses form a line with d0 = 1 m; "
                 "4 eye-bots take off and orbit on a circle), lockstep, 60 s simulated at 10 ticks/s. Only the "
                 "foot-bots' start poses depend on the seed. Definitions (docs/output.md):")
    lines.append("")
    lines.append("- **convergence**: the first time after which the line stays in band to the end of the run: RMS "
                 "distance to the best-fit line < 0.05 m and every neighbour spacing within 10% of d0; "
                 "\"never\" if the run ends out of band;")
    lines.append("- **entry**: the first time the spacing error is under 10%;")
    lines.append("- **overshoot**: the largest spacing error (max over neighbour pairs of |spacing - d0| / d0) "
                 "from entry to the end; at least the value at entry, just under 0.10, when the error only falls;")
    lines.append("- **rebound**: the largest rise of the spacing error above its lowest value so far, from entry on "
                 "(0 when it only falls; the swing back after the spacing passed d0 when it oscillates);")
    lines.append("- **final**: the spacing error at 60 s; **contacts**: new foot-bot contacts (centres closer than "
                 "0.17 m) over the run.")
    lines.append("")
    missed = [(s, r) for s in ("k7", "k15") for r in results[s] if r.get("missed_commands")]
    if missed:
        lines.append("Runs in which the lockstep barrier missed commands (the host was too busy for the tick "
                     "deadline; such a run is not the seed's deterministic one): " +
                     ", ".join(f"{s} seed {r['seed']} ({r['missed_commands']})" for s, r in missed) + ".")
    else:
        lines.append("No run missed a command at the lockstep barrier: every run is its seed's deterministic run.")
    retried = [(s, r) for s in ("k7", "k15") for r in results[s] if r.get("attempts", 1) > 1]
    if retried:
        lines.append("")
        lines.append("Rerun because a first attempt missed commands: " +
                     ", ".join(f"{s} seed {r['seed']} ({r['attempts']} attempts)" for s, r in retried) + ".")
    lines.append("")
    failed = [(s, r) for s in ("k7", "k15") for r in results[s] if r["exit"] != 0]
    if failed:
        lines.append("Runs that did not exit 0: " +
                     ", ".join(f"{s} seed {r['seed']} (exit {r['exit']})" for s, r in failed) + ".")
        lines.append("")

    lines.append("## Per seed (line, times in s)")
    lines.append("")
    lines.append("| seed | k7 convergence | k15 convergence | k7 entry | k15 entry | k7 overshoot | k15 overshoot | "
                 "k7 rebound | k15 rebound | k7 final | k15 final | k7 contacts | k15 contacts |")
    lines.append("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for a, b in zip(k7, k15):
        lines.append(f"| {a['seed']} | {fmt(a.get('convergence'), 1)} | {fmt(b.get('convergence'), 1)} | "
                     f"{fmt(a.get('band_entry'), 1)} | {fmt(b.get('band_entry'), 1)} | "
                     f"{fmt(a.get('overshoot'), 3)} | {fmt(b.get('overshoot'), 3)} | "
                     f"{fmt(a.get('rebound'), 3)} | {fmt(b.get('rebound'), 3)} | "
                     f"{fmt(a.get('final_spacing_error'), 3)} | {fmt(b.get('final_spacing_error'), 3)} | "
                     f"{a.get('collisions', '?')} | {b.get('collisions', '?')} |")
    lines.append("")

    lines.append("## Over the seeds")
    lines.append("")
    lines.append("Mean and median over the runs that converged (or entered the band); worst is the largest; "
                 "\"never\" counts the runs without a value.")
    lines.append("")
    lines.append("| metric | set | mean | median | worst | never |")
    lines.append("|---|---|---:|---:|---:|---:|")
    rows = [("convergence time (s)", "convergence", 1), ("band entry time (s)", "band_entry", 1),
            ("overshoot", "overshoot", 3), ("rebound", "rebound", 3),
            ("final spacing error", "final_spacing_error", 3), ("final RMS distance (m)", "final_rms", 4),
            ("eye-bot circle convergence (s)", "circle_convergence", 1), ("foot-bot contacts", "collisions", 1)]
    for title, key, digits in rows:
        for set_id, _, _ in SETS:
            mean, median, worst, missing = stats([r.get(key) for r in results[set_id]])
            lines.append(f"| {title} | {set_id} | {fmt(mean, digits)} | {fmt(median, digits)} | "
                         f"{fmt(worst, digits)} | {missing} |")
    lines.append("")
    both = [(a["convergence"], b["convergence"]) for a, b in zip(k7, k15)
            if a.get("convergence") is not None and b.get("convergence") is not None]
    if both:
        faster = sum(1 for x, y in both if y < x)
        slower = sum(1 for x, y in both if y > x)
        diffs = [y - x for x, y in both]
        lines.append(f"Paired over the {len(both)} seeds where both converged: k15 minus k7 convergence time, "
                     f"mean {statistics.mean(diffs):+.1f} s, median {statistics.median(diffs):+.1f} s; "
                     f"k15 faster on {faster}, slower on {slower}, equal on {len(both) - faster - slower}.")
        lines.append("")
    lines.append("![convergence per seed](comparison_convergence.png)")
    lines.append("")
    lines.append("![overshoot and rebound per seed](comparison_overshoot.png)")
    lines.append("")
    lines.append("![spacing error over time](comparison_spacing.png)")
    lines.append("")
    lines.append("Every run's own plots: `build/bin/swarm report DIR` on a run directory under the `--out` of the "
                 "command above.")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def plots(docs, seeds, results, duration):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"k7": "C0", "k15": "C3"}
    labels = {s: f"{s} ({label})" for s, label, _ in SETS}
    width = 0.38
    xs = list(range(len(seeds)))

    # Convergence time per seed; a run that never converged is a hatched bar to the end of the run.
    fig, ax = plt.subplots(figsize=(10, 4.5), dpi=100)
    for offset, (set_id, _, _) in zip((-width / 2, width / 2), SETS):
        for x, r in zip(xs, results[set_id]):
            v = r.get("convergence")
            ax.bar(x + offset, v if v is not None else duration, width, color=colors[set_id],
                   alpha=1.0 if v is not None else 0.25, hatch=None if v is not None else "//",
                   label=labels[set_id] if x == 0 else None)
    ax.set_xticks(xs)
    ax.set_xticklabels([str(s) for s in seeds])
    ax.set_xlabel("seed")
    ax.set_ylabel("line convergence time (s)")
    ax.set_title("Line convergence per seed (hatched: never converged within the run)")
    ax.grid(True, axis="y", linewidth=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(docs, "comparison_convergence.png"))
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), dpi=100, sharex=True)
    for ax, key, title in ((axes[0], "overshoot", "overshoot (max spacing error after entering the 10% band)"),
                           (axes[1], "rebound", "rebound (rise of the spacing error above its running minimum)")):
        for offset, (set_id, _, _) in zip((-width / 2, width / 2), SETS):
            vals = [r.get(key) for r in results[set_id]]
            ax.bar([x + offset for x in xs], [v if v is not None else float("nan") for v in vals], width,
                   color=colors[set_id], label=labels[set_id])
        if key == "overshoot":
            ax.axhline(SPACING_BAND, color="0.3", linestyle="--", linewidth=1, label="band 0.10")
        ax.set_yscale("log")  # a line that breaks up again swings to ~1, ten times a typical value
        ax.set_ylabel(key + " (log)")
        ax.set_title(title, fontsize=10, loc="left")
        ax.grid(True, axis="y", linewidth=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xticks(xs)
    axes[1].set_xticklabels([str(s) for s in seeds])
    axes[1].set_xlabel("seed")
    fig.tight_layout()
    fig.savefig(os.path.join(docs, "comparison_overshoot.png"))
    plt.close(fig)

    # Spacing error over time: median and quartiles over the seeds, per set, on the samples every run shares.
    fig, ax = plt.subplots(figsize=(10, 4.5), dpi=100)
    for set_id, _, _ in SETS:
        runs = [dict(r["spacing_series"]) for r in results[set_id] if r.get("spacing_series")]
        if not runs:
            continue
        times = sorted(set.intersection(*(set(r) for r in runs)))
        quartiles = [statistics.quantiles([r[t] for r in runs], n=4) if len(runs) > 1 else [r[t] for r in runs] * 3
                     for t in times]
        ax.semilogy(times, [q[1] for q in quartiles], color=colors[set_id],
                    label=f"{labels[set_id]}: median of {len(runs)} seeds")
        ax.fill_between(times, [q[0] for q in quartiles], [q[2] for q in quartiles], color=colors[set_id],
                        alpha=0.2, label="quartiles")
        ax.semilogy(times, [max(r[t] for r in runs) for t in times], color=colors[set_id], linewidth=0.6,
                    linestyle=":", label="worst seed")
    ax.axhline(SPACING_BAND, color="0.3", linestyle="--", linewidth=1, label="band 0.10")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("max spacing error (fraction of d0)")
    ax.set_title("Line spacing error over time (shaded: first to third quartile over the seeds)")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(docs, "comparison_spacing.png"))
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--swarm", default="build/bin/swarm", help="the swarm executable (default: build/bin/swarm)")
    parser.add_argument("--seeds", default="1-20", help="seeds, e.g. 1-20 or 3,5,8 (default: 1-20)")
    parser.add_argument("--out", default="out/compare_table31", help="run directories (default: out/compare_table31)")
    parser.add_argument("--docs", default="docs", help="where comparison.md and its PNGs go (default: docs)")
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    if len(seeds) < 1:
        sys.exit("compare_table31: no seeds")
    swarm = os.path.abspath(args.swarm)
    if not os.access(swarm, os.X_OK):
        sys.exit(f"compare_table31: {args.swarm} not found or not executable (build first)")
    os.chdir(REPO)
    command = "/usr/bin/python3 experiments/compare_table31.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    started = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    t0 = time.monotonic()
    results, sources = {}, {}
    with tempfile.TemporaryDirectory(prefix="compare_table31_") as tmpdir:
        for set_id, label, path in SETS:
            scenario, sources[set_id] = scenario_for(set_id, path, tmpdir)
            results[set_id] = []
            for seed in seeds:
                out_dir = os.path.join(args.out, f"{set_id}_seed{seed}")
                # A run whose lockstep barrier missed a command (a host too busy for the tick deadline) is not
                # the seed's deterministic run: run it again, up to ATTEMPTS times.
                for attempt in range(1, ATTEMPTS + 1):
                    r = run_one(swarm, scenario, seed, out_dir)
                    r["attempts"] = attempt
                    if not r.get("missed_commands"):
                        break
                results[set_id].append(r)
                print(f"{set_id} seed {seed:3d}: exit {r['exit']}, convergence {fmt(r.get('convergence'), 1)} s, "
                      f"overshoot {fmt(r.get('overshoot'), 3)}, {r['wall']:.1f} s wall", flush=True)
    elapsed = time.monotonic() - t0
    os.makedirs(args.docs, exist_ok=True)
    duration = max((r.get("simulated_time") or 0) for rs in results.values() for r in rs) or 60.0
    plots(args.docs, seeds, results, duration)
    write_markdown(os.path.join(args.docs, "comparison.md"), command, sources, seeds, results, started, elapsed)
    print(f"wrote {args.docs}/comparison.md and its PNGs")


if __name__ == "__main__":
    main()
