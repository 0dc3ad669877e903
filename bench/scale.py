#!/usr/bin/python3
"""bench/scale.py: the swarm with real agent processes, at growing sizes (issue 6's table).

For each number of agents N it writes a thesis-like scenario (N/2 foot-bots forming a spring-damper line, N/2
eye-bots on a circle; 10 ticks per simulated second), runs `swarm run` on it and measures:

  lockstep   simulated seconds per wall second, per-tick breakdown (world step stages, publish, waiting for
             agents), tick wall time p50/p99, command round trip p50/p99/max; over the ticks alone (start-up and
             shutdown left out): CPU time per tick of the world, of an agent and in total, how busy the machine
             was, and its context switches per tick (/proc/stat: the whole machine, so run it on an idle one)
  realtime   at the scenario's 10 Hz: the share of commands that missed their tick, round trip p50/p99/max, with
             the readings spread over 80 % of the tick (--reading-spread; 0 wakes every agent at the tick's start)
  start-up   `swarm run` launched -> tick 0 answered by every agent (simple discovery, or a Fast DDS discovery
             server with --discovery server)
  memory     resident memory, threads and file descriptors per agent and of the world, /dev/shm in use; per
             agent also PSS (shared pages divided among the processes mapping them: RSS counts the ~14 MB of
             shared libraries in full in every agent) and private memory (what the agent alone holds)

It prints a table, writes bench/results/scale.csv and scale.json and, when matplotlib is there (Debian's
python3-matplotlib, run with /usr/bin/python3), bench/results/scale_rtf.png: real-time factor against agents.

  bench/scale.py                                   the default table (8, 32, 100, 200, 400 agents)
  bench/scale.py --agents 8,32 --modes lockstep    a quick look
  bench/scale.py --discovery simple,server         start-up and speed under both discovery schemes

Binaries come from a Release build in build-bench (SWARM_BENCH_BUILD_DIR), built if needed. Standard library only.
"""

import argparse
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def build(build_dir):
    if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
        subprocess.run(["cmake", "-S", ROOT, "-B", build_dir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release"],
                       check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(build_dir, "CMakeCache.txt")) as cache:
        build_type = next((line.split("=", 1)[1].strip() for line in cache if line.startswith("CMAKE_BUILD_TYPE:")), "")
    if build_type != "Release":
        sys.exit(f"bench/scale.py: {build_dir} is a '{build_type}' build; benchmarks want Release")
    subprocess.run(["cmake", "--build", build_dir, "--target", "swarm", "swarm_world", "swarm_agent"], check=True,
                   stdout=subprocess.DEVNULL)
    return os.path.join(build_dir, "bin")


def scenario_xml(n, seconds, mode, seed, reading_spread=0.0):
    """The thesis' controllers at size n: ceil(n/2) foot-bots in a line, floor(n/2) eye-bots on a circle."""
    foot = (n + 1) // 2
    eye = n - foot
    # 1 robot per 2 square metres of floor for the foot-bots, walls around; eye-bots start spread below their
    # circle, whose circumference leaves each of them 1 m.
    side = max(8.0, math.ceil(math.sqrt(2.0 * foot) + 3.0))
    half = side / 2.0
    spread = half - 1.0
    radius = max(1.5, eye * 1.0 / (2.0 * math.pi))
    walls = "".join(
        f'<box id="wall_{name}" size="{sx},{sy},0.5" movable="false"><body position="{px},{py},0" '
        f'orientation="0,0,0"/></box>'
        for name, sx, sy, px, py in (("n", side, 0.1, 0, half - 0.05), ("s", side, 0.1, 0, -half + 0.05),
                                     ("e", 0.1, side, half - 0.05, 0), ("w", 0.1, side, -half + 0.05, 0)))
    eyes = ""
    if eye > 0:
        eyes = (f'<distribute><position method="uniform" min="{-spread},{-spread},0" max="{spread},{spread},0"/>'
                f'<orientation method="constant" values="0,0,0"/><entity quantity="{eye}" max_trials="1000">'
                f'<eye-bot id="eb" rab_range="5"><controller config="ebc"/></eye-bot></entity></distribute>')
    return f"""<?xml version="1.0" ?>
<argos-configuration>
  <framework><system threads="0"/>
    <experiment length="{seconds}" ticks_per_second="10" random_seed="{seed}"/></framework>
  <controllers>
    <spring_damper_line id="sdl"><actuators><differential_steering implementation="default"/>
      <range_and_bearing implementation="default"/></actuators><sensors><positioning implementation="default"/>
      <footbot_proximity implementation="default"/><range_and_bearing implementation="medium" medium="rab"/>
      </sensors><params k="7" c="1" lambda="4" d0="1"/></spring_damper_line>
    <eye_bot_circle id="ebc"><actuators><quadrotor_position implementation="default"/>
      <range_and_bearing implementation="default"/></actuators><sensors><positioning implementation="default"/>
      <range_and_bearing implementation="medium" medium="rab"/><eyebot_altitude implementation="default"/>
      </sensors><params altitude="3.0" radius="{radius:.3f}" orbit_speed="0.3"/></eye_bot_circle>
  </controllers>
  <arena size="{side},{side},4" center="0,0,2">{walls}
    <distribute><position method="uniform" min="{-spread},{-spread},0" max="{spread},{spread},0"/>
      <orientation method="uniform" min="0,0,0" max="360,0,0"/><entity quantity="{foot}" max_trials="1000">
      <foot-bot id="fb" rab_range="3"><controller config="sdl"/></foot-bot></entity></distribute>{eyes}
  </arena>
  <physics_engines><dynamics2d id="dyn2d" iterations="10"/><pointmass3d id="pm3d"/></physics_engines>
  <media><range_and_bearing id="rab" check_occlusions="true" noise_std_dev="0" packet_drop_prob="0"/></media>
  <cosimulation><time mode="{mode}" tick_deadline="5.0" liveliness_timeout="5.0" reading_spread="{reading_spread}"/>
  <output log_every="10"/>
  </cosimulation>
</argos-configuration>
"""


def children_of(pid):
    """Pids of the direct children of pid, with their command names."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        if int(fields[1]) == pid:
            out.append((int(entry), name))
    return out


def process_facts(pid):
    facts = {}
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                key, _, value = line.partition(":")
                if key == "VmRSS":
                    facts["rss_mb"] = int(value.split()[0]) / 1024.0
                elif key == "Threads":
                    facts["threads"] = int(value)
        facts["fds"] = len(os.listdir(f"/proc/{pid}/fd"))
    except OSError:
        return None
    return facts if "rss_mb" in facts else None


def memory_split(pid):
    """(PSS, private) MB of pid from /proc/<pid>/smaps_rollup. RSS counts every shared-library page the process
    maps, in each of the N agents; PSS shares each page among the processes mapping it, and private memory is
    what exiting the process would free."""
    pss = private = None
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                key, _, value = line.partition(":")
                if key == "Pss":
                    pss = int(value.split()[0]) / 1024.0
                elif key in ("Private_Clean", "Private_Dirty"):
                    private = (private or 0.0) + int(value.split()[0]) / 1024.0
    except OSError:
        return None
    return (pss, private) if pss is not None and private is not None else None


def shm_used_mb():
    st = os.statvfs("/dev/shm")
    return (st.f_blocks - st.f_bfree) * st.f_frsize / 2**20


class Sample:
    """Resident memory, threads and descriptors of the run's processes, sampled while it runs."""

    # smaps_rollup walks the page tables: read for this many agents per sample (in turn), not for all of them.
    SPLIT_PER_SAMPLE = 16

    def __init__(self):
        self.agent = []  # (rss_mb, threads, fds) per agent per sample
        self.agent_split = []  # (pss_mb, private_mb) of some agents per sample
        self.world = []
        self.shm_mb = 0.0
        self.turn = 0

    def take(self, children, shm_base):
        agents = [pid for pid, name in children if name.startswith("swarm_agent")]
        for k in range(min(self.SPLIT_PER_SAMPLE, len(agents))):
            split = memory_split(agents[(self.turn + k) % len(agents)])
            if split:
                self.agent_split.append(split)
        self.turn += self.SPLIT_PER_SAMPLE
        for pid, name in children:
            facts = process_facts(pid)
            if not facts:
                continue
            row = (facts["rss_mb"], facts.get("threads", 0), facts.get("fds", 0))
            if name.startswith("swarm_agent"):
                self.agent.append(row)
            elif name.startswith("swarm_world"):
                self.world.append(row)
        self.shm_mb = max(self.shm_mb, shm_used_mb() - shm_base)

    @staticmethod
    def mean(values):
        values = list(values)
        return sum(values) / max(1, len(values))

    @staticmethod
    def column(rows, i, how):
        return how(r[i] for r in rows) if rows else float("nan")


CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def process_cpu_s(pid):
    """User + system CPU seconds of one process (all its threads), or None once it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
    except OSError:
        return None
    fields = stat[stat.rindex(")") + 2:].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def system_counters():
    """(busy CPU seconds of the whole machine, context switches since boot, CPU seconds stolen by the
    hypervisor) from /proc/stat."""
    busy, switches, steal = 0.0, 0, 0.0
    with open("/proc/stat") as f:
        for line in f:
            if line.startswith("cpu "):
                v = [int(x) for x in line.split()[1:]]
                busy = (sum(v[:7]) - v[3] - v[4]) / CLOCK_TICKS  # all but idle, iowait and steal
                steal = v[7] / CLOCK_TICKS  # a virtual CPU waiting for a physical one: the host's other guests
            elif line.startswith("ctxt "):
                switches = int(line.split()[1])
    return busy, switches, steal


class Counters:
    """CPU time of the world, the agents and the discovery server, and the machine's busy time and context
    switches, sampled with their wall-clock time so that they can be read over the ticks alone (the world says
    when its ticks began and ended), leaving start-up and shutdown out."""

    def __init__(self):
        self.samples = []  # (epoch s, world cpu s, agents cpu s, server cpu s, busy s, context switches, steal s)
        self.cpu = {}      # pid -> (kind, newest cpu s): a process that exited keeps its last value

    def take(self, children):
        for pid, name in children:
            kind = "agent" if name.startswith("swarm_agent") else "world" if name.startswith("swarm_world") else \
                   "server" if name.startswith("fast-discovery") else None
            if kind:
                cpu = process_cpu_s(pid)
                if cpu is not None:
                    self.cpu[pid] = (kind, cpu)
        total = {"world": 0.0, "agent": 0.0, "server": 0.0}
        for kind, cpu in self.cpu.values():
            total[kind] += cpu
        busy, switches, steal = system_counters()
        self.samples.append((time.time(), total["world"], total["agent"], total["server"], busy, switches, steal))

    def between(self, t0, t1):
        """Each counter's increase from t0 to t1, interpolated between the samples around them."""
        def at(t):
            before = [x for x in self.samples if x[0] <= t]
            after = [x for x in self.samples if x[0] >= t]
            if not before or not after:
                return None
            a, b = before[-1], after[0]
            w = 0.0 if b[0] == a[0] else (t - a[0]) / (b[0] - a[0])
            return [a[i] + w * (b[i] - a[i]) for i in range(1, len(a))]
        v0, v1 = at(t0), at(t1)
        if v0 is None or v1 is None:
            return None
        return [y - x for x, y in zip(v0, v1)]


def repository_relative(argv):
    """The command line as it can be committed: paths inside the repository relative to its root."""
    def rel(arg):
        absolute = os.path.abspath(arg) if os.path.exists(arg) else arg
        return os.path.relpath(absolute, ROOT) if absolute.startswith(ROOT + os.sep) else arg
    return " ".join(rel(a) for a in argv)


def run_once(bin_dir, n, mode, seconds, discovery, seed, work, startup_timeout=900, spread=0.0, transport="udp"):
    scenario = os.path.join(work, f"scale_{n}_{mode}.argos")
    with open(scenario, "w") as f:
        f.write(scenario_xml(n, seconds, mode, seed, spread if mode == "realtime" else 0.0))
    out = os.path.join(work, f"out_{n}_{mode}_{discovery}")
    shutil.rmtree(out, ignore_errors=True)
    argv = [os.path.join(bin_dir, "swarm"), "run", scenario, "--out", out, "--quiet", "--startup-timeout",
            str(startup_timeout), "--discovery", discovery, "--transport", transport]
    shm_base = shm_used_mb()
    launched = time.time()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    sample = Sample()
    counters = Counters()

    def sampler():
        # A walk of /proc costs ~10 ms of CPU at 200 agents, 4 times a second; at nice 19 (this thread only, so
        # the next run's processes are not affected) it gives way to any agent woken meanwhile instead of
        # lengthening its round trip, and still runs in the machine's idle time.
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)
        next_sample = time.monotonic() + 1.0  # a run of 8 agents may be over in 2 s
        while proc.poll() is None:
            children = children_of(proc.pid)  # one walk of /proc serves both samplers
            counters.take(children)
            if time.monotonic() >= next_sample:
                sample.take(children, shm_base)
                next_sample = time.monotonic() + 1.0
            time.sleep(0.25)

    thread = threading.Thread(target=sampler, daemon=True)
    thread.start()
    output = proc.communicate()[0]
    thread.join()
    counters.take(children_of(proc.pid))
    if proc.returncode != 0:
        print(f"  {n} agents {mode} {discovery}: swarm run exited {proc.returncode}:\n{output[-2000:]}",
              file=sys.stderr)
        return None
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    ticks = max(1, summary["ticks"])
    timing = summary.get("timing", {})
    profile = summary.get("profile_ms_per_tick", {})
    startup = timing.get("startup", {})
    # The ticks after tick 0, bracketed by the world's own clock readings.
    t0, t1 = startup.get("first_tick_answered_epoch_s", 0), timing.get("run_end_epoch_s", 0)
    span = counters.between(t0, t1) if t0 and t1 > t0 else None
    per_tick = [v / max(1, ticks - 1) for v in span] if span else [float("nan")] * 6
    rt = timing.get("round_trip_ms", {})
    tw = timing.get("tick_wall_ms", {})
    missed = summary["messages"]["missed_commands"]
    row = {
        "agents": n, "mode": mode, "discovery": discovery, "transport": transport,
        "reading_spread": timing.get("reading_spread", 0.0), "ticks": summary["ticks"],
        "wall_s": round(summary["wall_time"], 3), "rtf": round(summary["real_time_factor"], 3),
        "ticks_per_s": round(summary["ticks"] / summary["wall_time"], 1) if summary["wall_time"] > 0 else 0,
        "startup_s": round(startup.get("first_tick_answered_epoch_s", launched) - launched, 2),
        "tick_p50_ms": round(tw.get("p50", 0), 3), "tick_p99_ms": round(tw.get("p99", 0), 3),
        "rtt_p50_ms": round(rt.get("p50", 0), 3), "rtt_p99_ms": round(rt.get("p99", 0), 3),
        "rtt_max_ms": round(rt.get("max", 0), 3),
        "missed_pct": round(100.0 * missed / (ticks * n), 3),
        "world_step_ms": round(sum(profile.get(k, 0) for k in ("commands", "physics", "sensing", "media")), 3),
        "publish_ms": round(profile.get("publish", 0), 3),
        "wait_ms": round(profile.get("waiting_for_agents", 0), 3),
        "cpu_world_ms": round(per_tick[0] * 1e3, 2),
        "cpu_agent_us": round(per_tick[1] * 1e6 / n, 1),
        "cpu_total_ms": round((per_tick[0] + per_tick[1] + per_tick[2]) * 1e3, 2),
        "busy_pct": round(100.0 * span[3] / (os.cpu_count() * (t1 - t0)), 1) if span else float("nan"),
        "ctx_switches_per_tick": round(per_tick[4], 1),
        # Of the machine's CPU time over the ticks, the share the hypervisor gave to other guests: a run with a
        # few % of it is not comparable with a quiet one.
        "steal_pct": round(100.0 * span[5] / (os.cpu_count() * (t1 - t0)), 1) if span else float("nan"),
        "agent_rss_mb": round(Sample.column(sample.agent, 0, Sample.mean), 1),
        "agent_rss_max_mb": round(Sample.column(sample.agent, 0, max), 1),
        "agent_pss_mb": round(Sample.column(sample.agent_split, 0, Sample.mean), 1),
        "agent_private_mb": round(Sample.column(sample.agent_split, 1, Sample.mean), 1),
        "agent_threads": Sample.column(sample.agent, 1, max),
        "agent_fds": Sample.column(sample.agent, 2, max),
        "world_rss_mb": round(Sample.column(sample.world, 0, max), 1),
        "shm_mb": round(sample.shm_mb, 1),
    }
    shutil.rmtree(out, ignore_errors=True)
    return row


COLUMNS = ["agents", "mode", "discovery", "transport", "reading_spread", "ticks", "wall_s", "rtf", "ticks_per_s", "startup_s", "tick_p50_ms",
           "tick_p99_ms", "rtt_p50_ms", "rtt_p99_ms", "rtt_max_ms", "missed_pct", "world_step_ms", "publish_ms",
           "wait_ms", "cpu_world_ms", "cpu_agent_us", "cpu_total_ms", "busy_pct", "steal_pct", "ctx_switches_per_tick",
           "agent_rss_mb", "agent_rss_max_mb", "agent_pss_mb", "agent_private_mb", "agent_threads", "agent_fds",
           "world_rss_mb", "shm_mb"]


def print_table(rows):
    widths = {c: max(len(c), *(len(str(r[c])) for r in rows)) for c in COLUMNS}
    print("  ".join(c.rjust(widths[c]) for c in COLUMNS))
    for r in rows:
        print("  ".join(str(r[c]).rjust(widths[c]) for c in COLUMNS))


def plot(rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("bench/scale.py: no matplotlib (apt-get install python3-matplotlib; run with /usr/bin/python3)",
              file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for mode, discovery in sorted({(r["mode"], r["discovery"]) for r in rows}):
        pts = sorted((r["agents"], r["rtf"]) for r in rows if r["mode"] == mode and r["discovery"] == discovery)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=f"{mode}, {discovery} discovery")
    ax.axhline(1.0, color="grey", linestyle=":", label="real time")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("agent processes")
    ax.set_ylabel("real-time factor (simulated s / wall s)")
    ax.set_title("swarm on one 2-core machine, thesis controllers, 10 ticks/s")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--agents", default="8,32,100,200,400", help="comma-separated agent counts")
    parser.add_argument("--modes", default="lockstep,realtime", help="lockstep, realtime or both")
    parser.add_argument("--discovery", default="server", help="simple, server or both, for the full runs")
    parser.add_argument("--startup-agents", default="8,100",
                        help="agent counts whose start-up is also measured with simple discovery (short lockstep runs, "
                             "3 minutes at most each; 400 does not start within them, bench/RESULTS.md); empty for "
                             "none")
    parser.add_argument("--lockstep-ticks", type=int, default=300, help="ticks per lockstep run")
    parser.add_argument("--realtime-seconds", type=float, default=20.0, help="simulated s per realtime run")
    parser.add_argument("--reading-spread", default="0.8",
                        help="comma-separated shares of the tick the world spreads the readings over in the realtime "
                             "runs (<time reading_spread>; 0 = every agent woken at the tick's start), one run each")
    parser.add_argument("--transport", default="udp",
                        help="udp (the default of swarm run), datasharing (its unsafe opt-in) or both, comma-separated: "
                             "every run once per transport, for an A/B in one sitting")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default=os.path.join(ROOT, "bench", "results"), help="results directory")
    parser.add_argument("--bin-dir", help="use these binaries as they are (no Release build; for trying the harness)")
    args = parser.parse_args()

    bin_dir = args.bin_dir or build(os.environ.get("SWARM_BENCH_BUILD_DIR", os.path.join(ROOT, "build-bench")))
    os.makedirs(args.out, exist_ok=True)
    with open("/proc/cpuinfo") as f:
        cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), "?")
    machine = (f"{os.cpu_count()} logical CPUs, {cpu}, {os.uname().sysname} {os.uname().release}, "
               f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())}, load average "
               f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"machine: {machine}")
    rows = []
    failed = []
    work = tempfile.mkdtemp(prefix="swarm_scale_")
    try:
        for discovery in args.discovery.split(","):
            for mode in args.modes.split(","):
                spreads = [float(v) for v in args.reading_spread.split(",")] if mode == "realtime" else [0.0]
                for n in (int(v) for v in args.agents.split(",")):
                    # Transports innermost, so that an A/B compares runs made minutes apart on the same host.
                    for spread, transport in ((s, t) for s in spreads for t in args.transport.split(",")):
                        seconds = args.lockstep_ticks / 10.0 if mode == "lockstep" else args.realtime_seconds
                        t0 = time.monotonic()
                        row = run_once(bin_dir, n, mode, seconds, discovery, args.seed, work, spread=spread,
                                       transport=transport)
                        if row:
                            rows.append(row)
                            label = f"{mode}" + (f" spread {spread:g}" if mode == "realtime" else "")
                            print(f"  {n:4d} agents  {label:19s}  {discovery:6s} discovery  {transport:11s}: "
                                  f"x{row['rtf']:.2f} real "
                                  f"time, start-up {row['startup_s']} s, missed {row['missed_pct']} %, round trip "
                                  f"p99 {row['rtt_p99_ms']} ms, agent {row['agent_rss_mb']} MB "
                                  f"({time.monotonic() - t0:.0f} s)", flush=True)
        # Start-up with simple discovery, against the discovery server rows above: short lockstep runs.
        for n in (int(v) for v in args.startup_agents.split(",") if v):
            if "simple" in args.discovery.split(","):
                continue  # measured in full above
            t0 = time.monotonic()
            row = run_once(bin_dir, n, "lockstep", 5.0, "simple", args.seed, work, startup_timeout=180)
            if row:
                rows.append(row)
                print(f"  {n:4d} agents  lockstep  simple discovery (start-up): start-up {row['startup_s']} s "
                      f"({time.monotonic() - t0:.0f} s)", flush=True)
            else:
                print(f"  {n:4d} agents  lockstep  simple discovery: did not start within 180 s", flush=True)
                failed.append({"agents": n, "discovery": "simple", "what": "not every agent connected within 180 s"})
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if not rows:
        sys.exit("bench/scale.py: no run completed")
    print()
    print_table(rows)
    with open(os.path.join(args.out, "scale.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    with open(os.path.join(args.out, "scale.json"), "w") as f:
        json.dump({"machine": machine, "command": repository_relative(sys.argv), "rows": rows, "failed": failed}, f,
                  indent=2)
    plot(rows, os.path.join(args.out, "scale_rtf.png"))


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.default_int_handler)
    main()
