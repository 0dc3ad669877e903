#!/usr/bin/python3
"""Convergence of the formations beyond the thesis scenario, measured over seeds.

Runs `swarm run experiments/<scenario> --seed S` (lockstep, the scenario's full length) for the 19-robot lattice,
the 12-robot circle and leader following, each at its scenario's own seed and at the seeds given, reads every
run's summary.json (docs/output.md), draws the plots of each scenario's own-seed run with `swarm report`, and
writes

  docs/behaviours.md            the command that produced it, per seed convergence time and final metrics,
                                the worst over the seeds against the bound the integration test asserts;
  docs/behaviours_<name>_trajectories.png, docs/behaviours_<name>_formation_error.png
                                the own-seed run's plots (swarm report).

The bounds below are the ones tests/integration/test_behaviour_runs.cpp asserts; keep the two in step.

Usage (from the repository root, after building):
  /usr/bin/python3 experiments/measure_behaviours.py [--swarm build/bin/swarm] [--seeds 1-10] [--out out/behaviours]
Standard library only (swarm report needs Debian's python3-matplotlib).
"""
import argparse
import json
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name, scenario, group, its own seed, the test's --duration and bound (s), the final metrics to tabulate.
BEHAVIOURS = [
    ("lattice19", "experiments/lattice19.argos", "sdlat", 19, 40, 30,
     ["links", "mean_link_error", "max_link_error", "well_linked_fraction"]),
    ("circle12", "experiments/circle12.argos", "sdc", 12, 30, 20,
     ["mean_radius", "radius_spread", "max_angular_gap_error_deg"]),
    ("leader_following", "experiments/leader_following.argos", "sdleader", 7, 60, 10,
     ["mean_link_error", "max_link_error", "detached_fraction", "leader_travel", "followers_travel"]),
]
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


def run_one(swarm, scenario, seed, out_dir, duration=None):
    os.makedirs(out_dir, exist_ok=True)
    cmd = [swarm, "run", os.path.join(REPO, scenario), "--seed", str(seed), "--out", out_dir, "--quiet"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    started = time.monotonic()
    with open(os.path.join(out_dir, "swarm.log"), "w") as log:
        code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    result = {"seed": seed, "exit": code, "wall": time.monotonic() - started}
    try:
        with open(os.path.join(out_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return result
    result["summary"] = summary
    result["missed"] = summary.get("messages", {}).get("missed_commands")
    return result


def run_checked(swarm, scenario, seed, out_dir, duration=None):
    """A run whose lockstep barrier missed a command (a host too busy for the tick deadline) is not its seed's
    deterministic run: run it again, up to ATTEMPTS times."""
    for attempt in range(1, ATTEMPTS + 1):
        r = run_one(swarm, scenario, seed, out_dir, duration)
        r["attempts"] = attempt
        if r["exit"] == 0 and r.get("missed") == 0:
            return r
    return r


def fmt(v, digits=2):
    if v is None:
        return "never"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{digits}f}"


def git_state():
    try:
        head = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "not under git"
    return f"commit {head}" + (" plus uncommitted changes" if dirty else "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--swarm", default=os.path.join(REPO, "build/bin/swarm"))
    parser.add_argument("--seeds", default="1-10")
    parser.add_argument("--out", default=os.path.join(REPO, "out/behaviours"))
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    docs = os.path.join(REPO, "docs")
    started = time.time()
    t0 = time.monotonic()
    sections = []
    for name, scenario, group, own_seed, test_duration, bound, keys in BEHAVIOURS:
        rows = []
        for seed in [own_seed] + [s for s in seeds if s != own_seed]:
            r = run_checked(args.swarm, scenario, seed, os.path.join(args.out, name, f"seed{seed}"))
            entry = r.get("summary", {}).get("formation", {}).get(group, {})
            r["convergence"] = entry.get("convergence_time")
            r["final"] = {k: entry.get(k) for k in keys}
            r["collisions"] = r.get("summary", {}).get("foot_bot_contacts", {}).get("collisions")
            rows.append(r)
            print(f"{name} seed {seed}: exit {r['exit']}, converged {fmt(r['convergence'], 1)} s, "
                  f"wall {r['wall']:.1f} s", file=sys.stderr)
        # The test's own run: the scenario's seed, cut to the test's duration.
        cut = run_checked(args.swarm, scenario, own_seed, os.path.join(args.out, name, "test_run"), test_duration)
        cut_entry = cut.get("summary", {}).get("formation", {}).get(group, {})
        own_dir = os.path.join(args.out, name, f"seed{own_seed}")
        report = subprocess.call([args.swarm, "report", own_dir])
        pictures = []
        if report == 0:
            for png in ("trajectories", "formation_error"):
                target = f"behaviours_{name}_{png}.png"
                shutil.copyfile(os.path.join(own_dir, f"{png}.png"), os.path.join(docs, target))
                pictures.append(target)
        sections.append((name, scenario, group, own_seed, test_duration, bound, keys, rows, cut, cut_entry, pictures))
    elapsed = time.monotonic() - t0

    command = "/usr/bin/python3 experiments/measure_behaviours.py"
    if args.seeds != "1-10":
        command += " --seeds " + shlex.quote(args.seeds)
    lines = [
        "# Behaviours: lattice, circle, leader following",
        "",
        "The formations beyond the thesis scenario (docs/comparison.md has the thesis' line and eye-bot circle), "
        "each from its `experiments/` file, lockstep, real processes over Fast DDS. Their convergence times below are "
        "measured by (from the repository root, after building):",
        "",
        "```sh",
        command,
        "```",
        "",
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime(started))}, {elapsed:.0f} s wall; sources {git_state()}.",
        "",
        "Convergence time (docs/output.md): the first sample time after which the group stays in its band to the end "
        "of the run. The bands:",
        "",
        "- **lattice** (`spring_damper_lattice`): mean link error < 10% of d0 and fewer than 5% of the robots with "
        "under two links (links: pairs closer than 1.2 d0);",
        "- **circle** (`spring_damper_circle`): mean radius within 5% of the target, radius spread < 5%, every "
        "angular gap within 10 degrees of 360/N;",
        "- **leader** (`spring_damper_leader`): every follower's links to its nearest and second-nearest robot "
        "within 10% of d0 (the worst link), and no follower outside the leader's cluster (the robots joined to "
        "it by pairs closer than 1.2 d0; `detached_fraction` < 0.05). The leader waits 30 s, ramps up for 10 s and cruises at 0.1 m/s, so the "
        "band must hold while the formation moves.",
        "",
        "The integration test `tests/integration/test_behaviour_runs.cpp` runs each scenario at its own seed, cut to "
        "a shorter duration to keep the suite fast, and asserts convergence before the bound below, plus the final "
        "metrics, exit 0, no orphan process and no stale /dev/shm file. The bound holds for that seed: its "
        "measured time with a margin (1.7x for the lattice, 2.5x for the circle, 3x for leader following, whose "
        "time is short): a change of the models that moves it a little does not fail the test, one that doubles "
        "it does. The other seeds show the spread, and some of them converge later "
        "than the bound: from unlucky starts a lattice or a circle takes longer to sort out. The test's run of "
        "the cut scenario is listed as \"test run\"; lockstep makes it the same run every time.",
        "",
        "Every scenario here uses Table 3.1's first set (k = 7, c = 1); `<name>_k15.argos` next to it is the same "
        "scenario with the second (k = 15, c = 1.5). Only the first set is measured here.",
        "",
    ]
    for name, scenario, group, own_seed, test_duration, bound, keys, rows, cut, cut_entry, pictures in sections:
        lines += [f"## {name} (`{scenario}`, group `{group}`)", ""]
        header = ["seed", "convergence (s)"] + keys + ["contacts", "wall (s)"]
        lines += ["| " + " | ".join(header) + " |", "|" + "---:|" * len(header)]
        for r in rows:
            cells = [str(r["seed"]) + (" (own)" if r["seed"] == own_seed else ""), fmt(r["convergence"], 1)]
            cells += [fmt(r["final"][k], 3) for k in keys]
            cells += [fmt(r["collisions"]), f"{r['wall']:.1f}"]
            if r["exit"] != 0 or r.get("missed"):
                cells[0] += f" (exit {r['exit']}, missed {r.get('missed')})"
            lines.append("| " + " | ".join(cells) + " |")
        times = [r["convergence"] for r in rows if r["convergence"] is not None]
        never = len(rows) - len(times)
        lines.append("")
        if times:
            lines.append(f"Over {len(rows)} seeds: mean {statistics.mean(times):.1f} s, median "
                         f"{statistics.median(times):.1f} s, worst {max(times):.1f} s; never converged: {never}. "
                         f"Test run (seed {own_seed}, cut at {test_duration} s): converged at "
                         f"{fmt(cut_entry.get('convergence_time'), 1)} s, wall {cut['wall']:.1f} s. "
                         f"**Bound asserted: {bound} s.**")
        reruns = [r for r in rows if r["attempts"] > 1]
        if reruns:
            lines.append("")
            lines.append("Rerun because an attempt missed commands at the lockstep barrier: " +
                         ", ".join(f"seed {r['seed']} ({r['attempts']} attempts)" for r in reruns) + ".")
        lines.append("")
        for p in pictures:
            lines += [f"![{name} {p}]({p})", ""]
    with open(os.path.join(docs, "behaviours.md"), "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")
    print(f"wrote docs/behaviours.md ({elapsed:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
