#!/usr/bin/python3
"""tests/faults/soak.py: a long realtime run under chaos kills, and whether the world leaks or stalls.

It writes bench/scale.py's thesis-like scenario of --agents robots (half foot-bots in a line, half eye-bots on a
circle, 10 ticks per second, readings spread over 80 % of the tick) with a --liveliness timeout of 1 s, runs it
in realtime for --minutes, and meanwhile kills a randomly drawn agent at --rate per second (Poisson, seeded),
restarting each once the world has marked it dead (tests/faults/campaign.py's fault engine, kills only, at most
--max-concurrent robots down at once). Every --sample seconds it reads the world's and the orchestrator's
resident memory (VmRSS), threads (/proc/<pid>/status) and open descriptors (/proc/<pid>/fd).

It reports campaign.py's table (survival, ticks, stalls: no tick advance for more than --stall s, detection and
rejoin delays, what is left afterwards) and, for the world and the orchestrator, the mean and largest RSS and
descriptor count over the first and the last --window minutes. Files: OUT/soak.json, OUT/soak.csv (the table),
OUT/samples.csv (one row per sample), OUT/faults.csv (one row per kill); the run's output in OUT/run/.
Exit code 0 when the world survived to the end of its duration and nothing was left behind.

  tests/faults/soak.py                                     100 agents, 30 minutes, a kill per second
  tests/faults/soak.py --agents 20 --minutes 3 --window 1  a short look

Standard library only; run with /usr/bin/python3.
"""

import argparse
import csv
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign  # noqa: E402
import scale  # noqa: E402  (bench/scale.py, on the path campaign.py set)


def window_stats(samples, key, t_from, t_to):
    values = [s[key] for s in samples if t_from <= s["t_s"] <= t_to and s.get(key) is not None]
    if not values:
        return {"n": 0, "mean": None, "max": None}
    return {"n": len(values), "mean": sum(values) / len(values), "max": max(values)}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    p.add_argument("--agents", type=int, default=100, help="robots in the scenario (100)")
    p.add_argument("--minutes", type=float, default=30.0, help="realtime run length, simulated = wall minutes (30)")
    p.add_argument("--sample", type=float, default=10.0, help="s between memory and descriptor samples (10)")
    p.add_argument("--window", type=float, default=5.0, help="minutes at the start and the end to compare (5)")
    campaign.add_run_arguments(p)
    campaign.add_fault_arguments(p, plan=False)
    p.set_defaults(rate=1.0, max_concurrent=10, end="wait", mode="realtime", exit_timeout=900.0)
    args = p.parse_args()
    args.soak = True
    args.duration = args.minutes * 60.0
    out = campaign.prepare(args, "soak")
    scenario = campaign.write_scale_scenario(os.path.join(out, f"soak_{args.agents}.argos"), args.agents,
                                             args.duration, "realtime", args.seed or 124, args.liveliness)
    run = campaign.Campaign(args, scenario, out)
    samples = []

    def sample(now):
        row = {"t_s": round(now - run.t_running, 1)}
        for name, pid in (("world", run.world_pid), ("swarm", run.proc.pid)):
            facts = scale.process_facts(pid) or {}
            row[f"{name}_rss_mb"] = facts.get("rss_mb")
            row[f"{name}_fds"] = facts.get("fds")
            row[f"{name}_threads"] = facts.get("threads")
        with run.poller.lock:
            row["tick"] = run.poller.last_tick
            row["robots_down"] = sum(1 for alive in run.poller.alive.values() if not alive)
        row["faults"] = len(run.episodes)
        samples.append(row)

    if not run.execute(None, f"{args.minutes} min, kills at {args.rate}/s",
                       before_drive=lambda: run.add_sampler(args.sample, sample)):
        return 1
    report = run.analyse()
    samples = [s for s in samples if s.get("world_rss_mb") is not None]  # the world's last moments are not a sample
    last_t = samples[-1]["t_s"] if samples else 0.0
    w = args.window * 60.0
    soak = {"samples": len(samples), "window_min": args.window, "sampled_s": last_t}
    rows = []
    for key, label in (("world_rss_mb", "world RSS MB"), ("world_fds", "world fds"), ("world_threads", "world threads"),
                       ("swarm_rss_mb", "orchestrator RSS MB"), ("swarm_fds", "orchestrator fds")):
        first, last = window_stats(samples, key, 0.0, w), window_stats(samples, key, last_t - w, last_t)
        soak[key] = {"first": first, "last": last}
        rows.append((f"{label}: first {args.window:g} min mean / max -> last mean / max",
                     f"{campaign.fmt(first['mean'], 1)} / {campaign.fmt(first['max'], 1)} -> "
                     f"{campaign.fmt(last['mean'], 1)} / {campaign.fmt(last['max'], 1)} (n={first['n']}, {last['n']})"))
    kills = [ep for ep in run.episodes]
    rows.append(("kills per second over the run", campaign.fmt(len(kills) / max(1.0, report["faults_wall_s"]), 2)))
    report["soak"] = soak
    report["extra_rows"] = rows
    with open(os.path.join(out, "samples.csv"), "w", newline="") as f:
        if samples:
            writer = csv.DictWriter(f, fieldnames=list(samples[0].keys()))
            writer.writeheader()
            writer.writerows(samples)
    report["samples"] = samples
    campaign.write_outputs(report, out, name="soak")
    print(f"results in {out}", file=sys.stderr)
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
