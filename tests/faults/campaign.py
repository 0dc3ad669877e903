#!/usr/bin/python3
"""tests/faults/campaign.py: random faults on a running swarm, and whether its world survives them.

It starts `swarm run SCENARIO` (any scenario), waits until the world ticks with every robot alive, then injects
faults on randomly drawn agents, seeded: freezes (SIGSTOP for a uniform --freeze-min..--freeze-max seconds, then
SIGCONT) and kills (SIGKILL, then `swarm restart` once the world has marked the robot dead). Faults start as a
Poisson process of --rate per second, at most --max-concurrent robots at a time in a fault (from the fault to
being alive again). Once every fault is over it stops the run (SIGINT; --end wait lets it run to its duration) and
measures:

  survival   the world process alive until the end, its exit code (0 completed, 130 stopped by the campaign),
             the run's exit code and summary.json `completed`
  ticks      ticks, ticks/s; the longest wall gap between tick advances seen in the status polls and every gap
             over --stall seconds (a stall); realtime also the world's own timing (summary.json `timing`:
             tick_wall_ms, round_trip_ms) and missed commands, and how far the ticks fell behind the wall clock
  detection  fault (kill or freeze start) -> the world marks the robot dead; p50/p99/max
  rejoin     restart or SIGCONT -> the world marks the robot alive again; p50/p99/max
             (both from the world's log, whose "X is dead" / "X is back" lines carry millisecond wall clock
             time; the same delays as seen in `swarm status` polls at ~20 Hz are reported beside them, coarser:
             the world publishes its status every 0.25 s)
  faults     counts by kind; freezes the world did and did not mark dead
  leftovers  after the run: files in /dev/shm (all, new since the start, and new ones no live process holds),
             swarm_world / swarm_agent / fast-discovery-server processes of this run still alive (and on the
             whole machine, for information)
  machine    load average and busy share of the CPUs over the run (the numbers depend on them)

It prints a table and writes OUT/campaign.json (everything), OUT/campaign.csv (the table as metric,value rows)
and OUT/faults.csv (one row per fault); the run's own output is in OUT/run/. Exit code 0 when the world survived,
every fault asked for was injected and nothing was left behind; 1 otherwise; 2 for bad arguments.

  tests/faults/campaign.py experiments/thesis.argos --freezes 20 --kills 5            a quick look
  tests/faults/campaign.py experiments/thesis.argos --duration 1000000 --freezes 1000 --kills 200 \\
      --max-concurrent 3 --out /tmp/thesis-campaign                                    lockstep thesis
  tests/faults/campaign.py --scale-agents 100 --mode realtime --duration 900 --kills 100 --freezes 200 \\
      --rate 1 --max-concurrent 8                                                      100 agents (bench/scale.py's)
  tests/faults/campaign.py experiments/thesis.argos --transport datasharing --freezes 200 --freeze-min 1.5 \\
      --kills 0 --duration 1000000                                                     the old, unsafe transport

The swarm binaries come from --bin-dir (default build/bin). The control requests go straight to the run's
control socket, the protocol `swarm status --json --run PID` and `swarm kill ROBOT --run PID` speak
(orchestrator/control.cpp); --via-cli runs the swarm binary for each instead (a process per 50 ms poll).
--signal-direct sends SIGSTOP and SIGCONT to the agent's pid itself instead of through `swarm stop/cont`.
Standard library only; run with /usr/bin/python3. tests/faults/soak.py builds on it (tests/faults/README.md).
"""

import argparse
import csv
import datetime
import json
import math
import os
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import scale  # noqa: E402  (bench/scale.py: its scenario generator and /proc readers)

# /proc/<pid>/comm is cut at 15 characters: "fast-discovery-server" reads "fast-discovery-".
PROCESS_NAMES = ("swarm_world", "swarm_agent", "fast-discovery-")
LOG_EVENT = re.compile(r"^\[(\d\d):(\d\d):(\d\d)\.(\d{3})\] \[world\] \[\w+\] (\S+) is (dead|back)\b.*\(tick (\d+)\)")


class ControlError(RuntimeError):
    pass


class Control:
    """Requests to one run's control channel: 'status', or '<kill|stop|cont|restart> ROBOT'."""

    def __init__(self, swarm, run_pid, via_cli=False):
        self.swarm = swarm
        self.run_pid = run_pid
        self.via_cli = via_cli
        self.path = f"/tmp/swarm-{os.getuid()}/{run_pid}.sock"

    def request(self, line, timeout=15.0):
        if self.via_cli:
            return self._cli(line, timeout)
        try:
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
                s.settimeout(timeout)
                s.connect(self.path)
                s.sendall((line + "\n").encode())
                data = b""
                while not data.endswith(b"\n"):
                    chunk = s.recv(65536)
                    if not chunk:
                        break
                    data += chunk
        except OSError as e:
            raise ControlError(f"{line}: {e}") from None
        try:
            return json.loads(data)
        except ValueError:
            raise ControlError(f"{line}: no answer") from None

    def _cli(self, line, timeout):
        words = line.split()
        argv = [self.swarm, words[0]] + words[1:] + ["--run", str(self.run_pid)] + (["--json"] if words[0] == "status" else [])
        try:
            done = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise ControlError(f"{line}: no answer in {timeout} s") from None
        if words[0] == "status":
            if done.returncode != 0:
                raise ControlError(f"{line}: {done.stderr.strip()}")
            return json.loads(done.stdout)
        return {"ok": done.returncode == 0, "message": (done.stdout + done.stderr).strip()}


def process_name(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
    except OSError:
        return None
    if stat[stat.rindex(")") + 2:].startswith("Z"):
        return None  # a zombie has exited; its parent has not reaped it yet
    return stat[stat.index("(") + 1:stat.rindex(")")]


def percentiles(values):
    """count, p50, p99, max (nearest rank) of a list of numbers; None for an empty list."""
    v = sorted(values)
    if not v:
        return {"count": 0, "p50": None, "p99": None, "max": None}
    rank = lambda q: v[min(len(v) - 1, max(0, math.ceil(q * len(v)) - 1))]  # noqa: E731
    return {"count": len(v), "p50": rank(0.50), "p99": rank(0.99), "max": v[-1]}


class Poller(threading.Thread):
    """Polls the run's status at ~20 Hz: ticks and their wall gaps, each robot's alive flag as it changes, the
    pids of the run's processes, whether the world process lives; every `sample_period` s calls the samplers."""

    def __init__(self, control, swarm_pid, world_pid, period=0.05, stall=2.0):
        super().__init__(daemon=True)
        self.control = control
        self.swarm_pid = swarm_pid
        self.world_pid = world_pid
        self.period = period
        self.stall = stall
        self.lock = threading.Lock()
        self.stop_event = threading.Event()
        self.samplers = []  # (period s, callable(now)), extra periodic work (the soak's memory samples)
        self.latest = None
        self.alive = {}        # robot -> newest alive flag
        self.process = {}      # robot -> newest process state
        self.pids = {}         # robot -> newest agent pid
        self.changes = {}      # robot -> [(epoch s, alive)] as the polls saw it change
        self.seen_pids = {}    # pid -> expected process name, every process of the run seen
        self.seen_pids[world_pid] = "swarm_world"
        self.polls = 0
        self.poll_errors = 0
        self.first = None      # (epoch, tick, sim time) of the first poll with a tick
        self.last_tick = None
        self.last_advance = None
        self.longest_gap = 0.0
        self.longest_gap_at_tick = None
        self.stalls = []       # {"from", "to", "gap_s", "tick"}
        self.max_behind = 0.0  # s the simulated time fell behind the wall clock since the first poll (realtime)
        self.world_died_at = None
        self.measure_until = None  # epoch the campaign stopped the run: tick gaps are measured up to it
        self.load = []         # (1-minute load average) per second
        self.busy0 = self.busy1 = None

    def run(self):
        next_slow = 0.0
        next_sample = {i: 0.0 for i in range(len(self.samplers))}
        while not self.stop_event.is_set():
            now = time.time()
            try:
                status = self.control.request("status", timeout=5.0)
                self._record(now, status)
            except ControlError:
                with self.lock:
                    self.poll_errors += 1
            if self.world_died_at is None and process_name(self.world_pid) is None:
                with self.lock:
                    self.world_died_at = time.time()
            if now >= next_slow:  # a walk of /proc: once a second
                for pid, name in scale.children_of(self.swarm_pid):
                    if name.startswith(PROCESS_NAMES):
                        self.seen_pids.setdefault(pid, name)
                self.load.append(os.getloadavg()[0])
                busy = scale.system_counters()
                if self.busy0 is None:
                    self.busy0 = (now, busy)
                self.busy1 = (now, busy)
                next_slow = now + 1.0
            for i, (period, sampler) in enumerate(self.samplers):
                if now >= next_sample[i]:
                    sampler(now)
                    next_sample[i] = now + period
            self.stop_event.wait(max(0.0, self.period - (time.time() - now)))
        # The gap still open at the end counts too, up to when the campaign stopped the run or the world went away
        # (after that the orchestrator writes its summary and answers no polls: not a stall).
        end = min(t for t in (self.measure_until, self.world_died_at, time.time()) if t is not None)
        if self.last_advance is not None and end > self.last_advance:
            self._gap(end, self.last_tick)

    def _gap(self, now, tick):
        gap = now - self.last_advance
        if gap > self.longest_gap:
            self.longest_gap, self.longest_gap_at_tick = gap, tick
        if gap > self.stall:
            self.stalls.append({"from": self.last_advance, "to": now, "gap_s": gap, "tick": tick})

    def _record(self, now, status):
        with self.lock:
            self.polls += 1
            self.latest = status
            for r in status.get("robots", []):
                robot = r["robot"]
                if r.get("pid", 0) > 0:
                    self.pids[robot] = r["pid"]
                    self.seen_pids.setdefault(r["pid"], "swarm_agent")
                self.process[robot] = r.get("process")
                if "alive" in r:
                    if self.alive.get(robot) != r["alive"]:
                        self.changes.setdefault(robot, []).append((now, r["alive"]))
                    self.alive[robot] = r["alive"]
            if "tick" not in status:
                return
            tick = status["tick"]
            if self.first is None:
                self.first = (now, tick, status["time"])
                self.last_tick, self.last_advance = tick, now
                return
            self.max_behind = max(self.max_behind, (now - self.first[0]) - (status["time"] - self.first[2]))
            if tick != self.last_tick and (self.measure_until is None or now <= self.measure_until):
                self._gap(now, self.last_tick)
                self.last_tick, self.last_advance = tick, now

    def changed_since(self, robot, since, to):
        """Epoch of the first poll at or after `since` that saw robot's alive flag become `to`, or None."""
        with self.lock:
            for t, alive in self.changes.get(robot, []):
                if t >= since and alive == to:
                    return t
        return None

    def machine(self):
        out = {"load_avg_1min_mean": sum(self.load) / len(self.load) if self.load else None,
               "load_avg_1min_max": max(self.load) if self.load else None, "cpus": os.cpu_count()}
        if self.busy0 and self.busy1 and self.busy1[0] > self.busy0[0]:
            wall = (self.busy1[0] - self.busy0[0]) * os.cpu_count()
            out["busy_pct"] = 100.0 * (self.busy1[1][0] - self.busy0[1][0]) / wall
            out["steal_pct"] = 100.0 * (self.busy1[1][2] - self.busy0[1][2]) / wall
        return out


class Episode:
    """One fault on one robot, from injection until the robot is alive again (or given up on)."""

    def __init__(self, kind, robot, pid, t_inject, tick, freeze_s=None):
        self.kind, self.robot, self.pid, self.t_inject, self.tick = kind, robot, pid, t_inject, tick
        self.freeze_s = freeze_s
        self.t_resume = None    # SIGCONT or restart sent
        self.restart_at = None  # kills: when to restart (after the world marked it dead)
        self.new_pid = None
        self.t_done = None
        self.error = None
        self.dead_log = self.back_log = self.dead_poll = self.back_poll = None

    def row(self, t0):
        rel = lambda t: None if t is None else round(t - t0, 3)  # noqa: E731
        diff = lambda a, b: None if a is None or b is None else round(a - b, 3)  # noqa: E731
        return {"kind": self.kind, "robot": self.robot, "pid": self.pid, "new_pid": self.new_pid,
                "tick_at_fault": self.tick, "fault_s": rel(self.t_inject),
                "freeze_s": None if self.freeze_s is None else round(self.freeze_s, 3),
                "resume_s": rel(self.t_resume), "marked_dead": self.dead_log is not None,
                "detect_s": diff(self.dead_log, self.t_inject), "rejoin_s": diff(self.back_log, self.t_resume),
                "detect_poll_s": diff(self.dead_poll, self.t_inject), "rejoin_poll_s": diff(self.back_poll, self.t_resume),
                "error": self.error}


class Campaign:
    """The run, the poller and the fault engine; `analyse` turns what they saw into the report."""

    def __init__(self, args, scenario, out):
        self.args = args
        self.scenario = scenario
        self.out = out
        self.run_dir = os.path.join(out, "run")
        self.bin_dir = os.path.abspath(args.bin_dir)
        self.swarm = os.path.join(self.bin_dir, "swarm")
        self.rng = random.Random(args.seed_faults)
        self.episodes = []
        self.active = {}  # robot -> Episode
        self.notes = []
        self.proc = None
        self.poller = None
        self.interrupted_by_us = False
        self.ended_early = False

    # ---- the run ------------------------------------------------------------------------------------------
    def start(self):
        a = self.args
        argv = [self.swarm, "run", self.scenario, "--out", self.run_dir, "--bin-dir", self.bin_dir]
        for flag in ("mode", "duration", "transport", "seed", "discovery", "startup_timeout"):
            value = getattr(a, flag)
            if value is not None:
                argv += ["--" + flag.replace("_", "-"), str(value)]
        self.argv = argv
        os.makedirs(self.run_dir, exist_ok=True)
        self.shm_before = set(os.listdir("/dev/shm"))
        self.t_launch = time.time()
        log = open(os.path.join(self.out, "swarm_run.log"), "w")
        self.proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()
        control = Control(self.swarm, self.proc.pid, a.via_cli)
        deadline = time.time() + a.wait_timeout
        world_pid = None
        while time.time() < deadline and self.proc.poll() is None:
            if world_pid is None:
                world_pid = next((p for p, n in scale.children_of(self.proc.pid) if n == "swarm_world"), None)
            try:
                status = control.request("status", timeout=5.0) if os.path.exists(control.path) else {}
            except ControlError:
                status = {}
            robots = status.get("robots", [])
            if world_pid and status.get("tick", 0) >= 1 and robots and all(r.get("alive") for r in robots):
                self.robots = [r["robot"] for r in robots]
                self.poller = Poller(control, self.proc.pid, world_pid, period=a.poll, stall=a.stall)
                self.world_pid = world_pid
                self.t_running = time.time()
                return True
            time.sleep(0.1)
        return False

    def add_sampler(self, period, fn):
        self.poller.samplers.append((period, fn))

    def running(self):
        return self.proc.poll() is None and self.poller.world_died_at is None

    # ---- the fault engine ---------------------------------------------------------------------------------
    def inject(self, kind, robot):
        p = self.poller
        with p.lock:
            pid = p.pids.get(robot)
            tick = p.last_tick
        t = time.time()
        ep = Episode(kind, robot, pid, t, tick,
                     self.rng.uniform(self.args.freeze_min, self.args.freeze_max) if kind == "freeze" else None)
        if kind == "freeze" and self.args.signal_direct:
            try:
                os.kill(pid, signal.SIGSTOP)
                ok, message = True, ""
            except OSError as e:
                ok, message = False, str(e)
        else:
            ok, message = self.send("stop" if kind == "freeze" else "kill", robot)
        if not ok:
            self.notes.append(f"{kind} {robot}: {message}")
            return None
        self.episodes.append(ep)
        self.active[robot] = ep
        return ep

    def send(self, action, robot):
        try:
            r = self.poller.control.request(f"{action} {robot}")
        except ControlError as e:
            return False, str(e)
        return bool(r.get("ok")), r.get("message", "")

    def advance(self, ep, now):
        """One step of an episode's life; True once it is over."""
        a = self.args
        if ep.t_resume is None:
            if ep.kind == "freeze":
                if now < ep.t_inject + ep.freeze_s:
                    return False
                ep.t_resume = time.time()
                if a.signal_direct:
                    try:
                        os.kill(ep.pid, signal.SIGCONT)
                    except OSError as e:
                        ep.error = f"cont: {e}"
                else:
                    ok, message = self.send("cont", ep.robot)
                    if not ok:
                        ep.error = f"cont: {message}"
                return False
            if ep.restart_at is None:
                dead = self.poller.changed_since(ep.robot, ep.t_inject, False)
                if dead is not None:
                    ep.restart_at = now + self.rng.uniform(a.restart_min, a.restart_max)
                elif now - ep.t_inject > a.detect_timeout:
                    ep.error = f"not marked dead within {a.detect_timeout} s"
                    ep.restart_at = now
                return False
            if now < ep.restart_at:
                return False
            ep.t_resume = time.time()
            ok, message = self.send("restart", ep.robot)
            if not ok:
                ep.error = f"restart: {message}"
                return True
            m = re.search(r"pid (\d+)", message)
            if m:
                ep.new_pid = int(m.group(1))
                self.poller.seen_pids.setdefault(ep.new_pid, "swarm_agent")
            return False
        # Resumed: over once the polls show it alive (a status written after the resume) and running.
        with self.poller.lock:
            alive = self.poller.alive.get(ep.robot)
            process = self.poller.process.get(ep.robot)
        if alive and process == "running" and now > ep.t_resume + a.settle_poll:
            return True
        if now - ep.t_resume > a.rejoin_timeout:
            ep.error = (ep.error + "; " if ep.error else "") + f"not alive again within {a.rejoin_timeout} s"
            return True
        return False

    def drive(self, plan, until=None):
        """Injects the faults of `plan` (a list of kinds, or None for kills without end) until done, `until`
        (epoch) or the end of the run."""
        a = self.args
        self.poller.start()
        next_start = time.time() + self.rng.expovariate(a.rate)
        remaining = list(plan) if plan is not None else None
        while self.running():
            now = time.time()
            if until is not None and now >= until:
                break
            for robot, ep in list(self.active.items()):
                if self.advance(ep, now):
                    ep.t_done = now
                    del self.active[robot]
            more = remaining is None or len(remaining) > 0
            if not more and not self.active:
                break
            if more and now >= next_start and len(self.active) < a.max_concurrent:
                with self.poller.lock:
                    ready = [r for r in self.robots if r not in self.active and self.poller.alive.get(r)
                             and self.poller.process.get(r) == "running"]
                if ready:
                    kind = remaining.pop(0) if remaining is not None else "kill"
                    self.inject(kind, self.rng.choice(ready))
                    next_start = max(next_start + self.rng.expovariate(a.rate), now)
            time.sleep(0.02)
        if self.proc.poll() is not None or self.poller.world_died_at is not None:
            self.ended_early = remaining is None or len(remaining) > 0 or bool(self.active)
        self.unplanned = len(remaining) if remaining is not None else 0

    def finish(self):
        """Lets the robots settle, ends the run (SIGINT) unless --end wait, and waits for it to exit."""
        a = self.args
        if self.proc.poll() is None and self.poller.world_died_at is None:
            time.sleep(a.settle)
            if a.end == "interrupt" and self.proc.poll() is None:
                self.interrupted_by_us = True
                self.t_interrupt = time.time()
                self.poller.measure_until = self.t_interrupt
                self.proc.send_signal(signal.SIGINT)
        try:
            self.rc = self.proc.wait(timeout=a.exit_timeout)
        except subprocess.TimeoutExpired:
            self.notes.append(f"swarm run did not exit within {a.exit_timeout} s of the end; SIGTERM")
            self.proc.terminate()
            self.rc = self.proc.wait()
        self.t_exit = time.time()
        self.poller.stop_event.set()
        self.poller.join()

    def execute(self, plan, announce, before_drive=None):
        """start, drive(plan), finish; False (and the run stopped) if it never ticked with every robot alive. Ctrl-C
        stops the run too."""
        name = os.path.basename(sys.argv[0])
        signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            if not self.start():
                self.proc.terminate()
                self.proc.wait()
                print(f"{name}: the run did not start ticking with every robot alive; see {self.out}", file=sys.stderr)
                for line in tail(os.path.join(self.out, "swarm_run.log"), 5):
                    print("swarm run:", line, file=sys.stderr)
                return False
            if before_drive:
                before_drive()
            print(f"{name}: run {self.proc.pid} ticking with {len(self.robots)} robots; {announce}", file=sys.stderr,
                  flush=True)
            self.drive(plan)
            self.finish()
        except KeyboardInterrupt:
            if self.proc is not None:
                self.proc.send_signal(signal.SIGINT)
                self.proc.wait()
            raise
        return True

    # ---- what was seen ------------------------------------------------------------------------------------
    def world_log_events(self):
        """(epoch s, robot, 'dead'|'back', tick) from the world's log, whose lines carry local wall time of day."""
        start = datetime.datetime.fromtimestamp(self.t_launch)
        midnight = datetime.datetime(start.year, start.month, start.day).timestamp()
        events = []
        try:
            with open(os.path.join(self.run_dir, "logs", "world.log"), errors="replace") as f:
                for line in f:
                    m = LOG_EVENT.match(line)
                    if not m:
                        continue
                    h, mi, s, ms = (int(x) for x in m.groups()[:4])
                    t = midnight + h * 3600 + mi * 60 + s + ms / 1000.0
                    while t < self.t_launch - 60:  # past midnight
                        t += 86400
                    events.append((t, m.group(5), m.group(6), int(m.group(7))))
        except OSError:
            pass
        return events

    def unfaulted_deaths(self, log):
        """The world's dead marks of robots not in a fault then (from the fault to 1 s after its cont or restart):
        agents that were running and still did not answer within the liveliness timeout (a starved machine)."""
        windows = {}
        for ep in self.episodes:
            windows.setdefault(ep.robot, []).append((ep.t_inject, (ep.t_resume or ep.t_done or float("inf")) + 1.0))
        return [{"robot": robot, "at_s": round(t - self.t_running, 3), "tick": tick} for t, robot, ev, tick in log
                if ev == "dead" and t >= self.t_running and not any(a <= t <= b for a, b in windows.get(robot, []))]

    def match_events(self):
        by_robot = {}
        for ep in self.episodes:
            by_robot.setdefault(ep.robot, []).append(ep)
        log = self.world_log_events()
        for robot, eps in by_robot.items():
            eps.sort(key=lambda e: e.t_inject)
            mine = [e for e in log if e[1] == robot]
            for i, ep in enumerate(eps):
                end = eps[i + 1].t_inject if i + 1 < len(eps) else float("inf")
                ep.dead_log = next((t for t, _, ev, _ in mine if ev == "dead" and ep.t_inject <= t < end), None)
                if ep.dead_log is not None and ep.t_resume is not None:
                    ep.back_log = next((t for t, _, ev, _ in mine
                                        if ev == "back" and t >= max(ep.t_resume, ep.dead_log) and t < end), None)
                with self.poller.lock:
                    changes = self.poller.changes.get(robot, [])
                    ep.dead_poll = next((t for t, alive in changes if not alive and ep.t_inject <= t < end), None)
                    if ep.dead_poll is not None and ep.t_resume is not None:
                        ep.back_poll = next((t for t, alive in changes
                                             if alive and t >= max(ep.t_resume, ep.dead_poll) and t < end), None)
        return log

    def leftovers(self):
        """What the run left: /dev/shm files and processes. Checked twice, 3 s apart, if the first finds any."""
        for attempt in range(2):
            shm = sorted(os.listdir("/dev/shm"))
            new = [f for f in shm if f not in self.shm_before]
            held = held_shm_files() if new else set()
            # a port's semaphore is not mapped between uses: it belongs to its port
            unheld = [f for f in new if f not in held and not (
                f.startswith("sem.") and f.endswith("_mutex") and f[len("sem."):-len("_mutex")] in held)]
            ours = sorted((pid, name) for pid, name in self.poller.seen_pids.items()
                          if (process_name(pid) or "").startswith(name[:15]))
            machine = {}
            for entry in os.listdir("/proc"):
                if entry.isdigit():
                    name = process_name(int(entry)) or ""
                    if name.startswith(PROCESS_NAMES):
                        machine[name] = machine.get(name, 0) + 1
            if (not unheld and not ours) or attempt == 1:
                break
            time.sleep(3)
        return {"shm_files": len(shm), "shm_new": new, "shm_new_unheld": unheld,
                "processes_ours": [{"pid": p, "name": n} for p, n in ours], "processes_machine": machine}

    def analyse(self):
        a = self.args
        log = self.match_events()
        summary = read_json(os.path.join(self.run_dir, "summary.json"))
        world_result = read_json(os.path.join(self.run_dir, "world_result.json"))
        world_exit = next((p.get("exit") for p in summary.get("processes", []) if p.get("name") == "world"), None)
        if world_exit is None:  # no summary: the orchestrator said how the world ended
            m = re.search(r"the world exited \((signal|code) (\d+)\)", "\n".join(tail(os.path.join(self.out, "swarm_run.log"), 20)))
            world_exit = f"{m.group(1)} {m.group(2)}" if m else None
        p = self.poller
        # The world lived to the end if it was still there when the campaign stopped the run, or, left to run its
        # duration, if it exited 0 (completed); a world that went away before either died.
        if self.interrupted_by_us:
            world_alive_to_end = p.world_died_at is None or p.world_died_at >= self.t_interrupt
        else:
            world_alive_to_end = world_exit == "code 0" and bool(summary.get("completed"))
        allowed_rc = (0, 130) if self.interrupted_by_us else (0,)
        allowed_exit = ("code 0", "code 130") if self.interrupted_by_us else ("code 0",)
        survived = world_alive_to_end and world_exit in allowed_exit and self.rc in allowed_rc
        eps = self.episodes
        t0 = self.t_running
        kinds = {}
        for ep in eps:
            kinds[ep.kind] = kinds.get(ep.kind, 0) + 1
        restarts = sum(1 for ep in eps if ep.kind == "kill" and ep.t_resume is not None and
                       not (ep.error or "").startswith("restart"))
        freezes = [ep for ep in eps if ep.kind == "freeze"]
        live_to = liveliness_timeout(self.scenario)
        faults = {
            "by_kind": kinds, "restarts": restarts,
            "freezes_marked_dead": sum(1 for ep in freezes if ep.dead_log is not None),
            "freezes_not_marked_dead": sum(1 for ep in freezes if ep.dead_log is None),
            # a freeze of over twice the liveliness timeout the world did not notice would be a defect
            "long_freezes_not_marked_dead": sum(1 for ep in freezes if ep.dead_log is None and ep.t_done
                                                and ep.freeze_s > 2 * live_to),
            "kills_not_marked_dead": sum(1 for ep in eps if ep.kind == "kill" and ep.dead_log is None),
            "not_rejoined": sum(1 for ep in eps if ep.dead_log is not None and ep.back_log is None and ep.t_done),
            "in_progress_at_end": sum(1 for ep in eps if ep.t_done is None),
            "errors": sum(1 for ep in eps if ep.error), "not_injected": self.unplanned + len(self.notes),
        }
        unfaulted = self.unfaulted_deaths(log)
        faults["unfaulted_marked_dead"] = len(unfaulted)
        faults["unfaulted_list"] = unfaulted[:200]
        delays = {}
        for name, attr, since in (("detect", "dead_log", "t_inject"), ("rejoin", "back_log", "t_resume"),
                                  ("detect_poll", "dead_poll", "t_inject"), ("rejoin_poll", "back_poll", "t_resume")):
            for kind in ("kill", "freeze"):
                values = [getattr(ep, attr) - getattr(ep, since) for ep in eps
                          if ep.kind == kind and getattr(ep, attr) is not None and getattr(ep, since) is not None]
                delays[f"{name}_{kind}"] = percentiles(values)
        timing = summary.get("timing", world_result.get("timing", {}))
        ticks = {"ticks": summary.get("ticks", world_result.get("ticks")),
                 "simulated_time": summary.get("simulated_time"), "wall_time": summary.get("wall_time"),
                 "ticks_per_s": (summary["ticks"] / summary["wall_time"]) if summary.get("wall_time") else None,
                 "longest_tick_gap_s": p.longest_gap, "longest_gap_at_tick": p.longest_gap_at_tick,
                 "stall_threshold_s": a.stall, "stalls": len(p.stalls),
                 "stall_list": [{"from_s": round(s["from"] - t0, 3), "gap_s": round(s["gap_s"], 3), "tick": s["tick"]}
                                for s in p.stalls],
                 "missed_commands": summary.get("messages", {}).get("missed_commands"),
                 "tick_wall_ms": timing.get("tick_wall_ms"), "round_trip_ms": timing.get("round_trip_ms"),
                 "repair_resends": timing.get("repair_resends")}
        mode = summary.get("mode") or a.mode or scenario_mode(self.scenario)
        if mode == "realtime":
            ticks["max_behind_wall_s"] = p.max_behind
            start, stop = timing.get("startup", {}).get("first_tick_answered_epoch_s"), timing.get("run_end_epoch_s")
            if start and stop and summary.get("simulated_time") is not None and summary.get("ticks"):
                period = summary["simulated_time"] / summary["ticks"]
                ticks["behind_at_end_s"] = (stop - start) - (summary["simulated_time"] - period)
        left = self.leftovers()
        wanted = len(eps) + self.unplanned
        report = {
            "command": self.argv, "campaign_argv": sys.argv, "scenario": self.scenario,
            "date_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(self.t_launch)),
            "machine": dict(machine_facts(), **p.machine()), "mode": mode,
            "transport": summary.get("transport", a.transport), "robots": len(self.robots),
            "liveliness_timeout_s": live_to,
            "campaign_wall_s": round(self.t_exit - self.t_launch, 1), "t0_epoch": t0,
            "faults_wall_s": round((max((ep.t_done or ep.t_inject) for ep in eps) - t0) if eps else 0.0, 1),
            "survival": {"survived": survived, "world_alive_to_end": world_alive_to_end,
                         "world_died_s": None if p.world_died_at is None else round(p.world_died_at - t0, 3),
                         "world_exit": world_exit, "run_exit_code": self.rc, "completed": summary.get("completed"),
                         "interrupted_by_campaign": self.interrupted_by_us,
                         "interrupt_s": round(self.t_interrupt - t0, 3) if self.interrupted_by_us else None,
                         "run_ended_before_the_faults": self.ended_early,
                         "world_log_tail": tail(os.path.join(self.run_dir, "logs", "world.log"), 6) if not survived else []},
            "ticks": ticks, "faults": faults, "delays_s": delays, "leftovers": left,
            "polls": p.polls, "poll_errors": p.poll_errors, "world_log_events": len(log),
            "summary_faults_injected": len(summary.get("faults", {}).get("injected", [])),
            "notes": self.notes, "episodes": [ep.row(t0) for ep in eps],
        }
        clean = not left["shm_new_unheld"] and not left["processes_ours"]
        # The soak injects until the run ends; a campaign must have injected every fault it was asked for.
        complete = a.soak or (faults["not_injected"] == 0 and not self.ended_early and wanted > 0)
        report["ok"] = survived and clean and complete
        return report


def held_shm_files():
    """Names of /dev/shm files some live process maps or has open."""
    held = set()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/maps") as f:
                for line in f:
                    if "/dev/shm/" in line:
                        held.add(line.rsplit("/dev/shm/", 1)[1].split()[0])
            for fd in os.listdir(f"/proc/{entry}/fd"):
                target = os.readlink(f"/proc/{entry}/fd/{fd}")
                if target.startswith("/dev/shm/"):
                    held.add(target[len("/dev/shm/"):].split()[0])
        except OSError:
            continue
    return held


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def tail(path, n):
    try:
        with open(path, errors="replace") as f:
            return [line.rstrip() for line in f.readlines()[-n:]]
    except OSError:
        return []


def liveliness_timeout(scenario):
    try:
        with open(scenario) as f:
            m = re.search(r'liveliness_timeout="([^"]+)"', f.read())
        return float(m.group(1)) if m else 1.0
    except (OSError, ValueError):
        return 1.0


def scenario_mode(scenario):
    try:
        with open(scenario) as f:
            m = re.search(r'<time[^>]*mode="(\w+)"', f.read())
        return m.group(1) if m else None
    except OSError:
        return None


def machine_facts():
    model = ""
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return {"nproc": os.cpu_count(), "cpu_model": model, "kernel": os.uname().release}


def write_scale_scenario(path, n, seconds, mode, seed, liveliness, spread=0.8):
    """bench/scale.py's thesis-like scenario of n agents, with the given liveliness timeout (scale.py's own is
    5 s, for start-up on a loaded machine; the project's default is 1 s)."""
    xml, count = re.subn(r'liveliness_timeout="[^"]*"', f'liveliness_timeout="{liveliness}"',
                         scale.scenario_xml(n, seconds, mode, seed, spread if mode == "realtime" else 0.0))
    if count != 1:
        raise SystemExit("campaign.py: bench/scale.py's scenario has no liveliness_timeout to set")
    with open(path, "w") as f:
        f.write(xml)
    return path


# ---- the report ------------------------------------------------------------------------------------------
def fmt(v, digits=3):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def delay_text(d):
    return f"{fmt(d['p50'])} / {fmt(d['p99'])} / {fmt(d['max'])} (n={d['count']})" if d["count"] else "- (n=0)"


def table_rows(r):
    s, t, f, d, left, m = r["survival"], r["ticks"], r["faults"], r["delays_s"], r["leftovers"], r["machine"]
    rows = [
        ("world survived", "yes" if s["survived"] else "NO"),
        ("world alive to the end", "yes" if s["world_alive_to_end"] else f"no (died {fmt(s['world_died_s'])} s after the start)"),
        ("world exit", s["world_exit"]),
        ("run exit code", s["run_exit_code"]),
        ("completed", s["completed"]),
        ("mode / transport / robots", f"{r['mode']} / {r['transport']} / {r['robots']}"),
        ("ticks (ticks/s)", f"{t['ticks']} ({fmt(t['ticks_per_s'], 1)})"),
        ("longest wall gap between ticks s", fmt(t["longest_tick_gap_s"])),
        (f"stalls (no tick for > {t['stall_threshold_s']} s)", t["stalls"]),
        ("missed commands", t["missed_commands"]),
    ]
    if t.get("tick_wall_ms"):
        w = t["tick_wall_ms"]
        rows.append(("tick wall ms p50 / p99 / max", f"{fmt(w.get('p50'))} / {fmt(w.get('p99'))} / {fmt(w.get('max'))}"))
    if "max_behind_wall_s" in t:
        rows.append(("ticks behind wall clock s, max (polls)", fmt(t["max_behind_wall_s"])))
        rows.append(("ticks behind wall clock s, at the end", fmt(t.get("behind_at_end_s"))))
    rows += [
        ("faults by kind", ", ".join(f"{k} {v}" for k, v in sorted(f["by_kind"].items()) + [("restart", f["restarts"])])),
        ("freezes marked dead / not", f"{f['freezes_marked_dead']} / {f['freezes_not_marked_dead']}"
                                      f" (longer than 2x liveliness, not marked: {f['long_freezes_not_marked_dead']})"),
        ("kills not marked dead", f["kills_not_marked_dead"]),
        ("robots marked dead without a fault", f["unfaulted_marked_dead"]),
        ("marked dead, never back (in a fault at the end)", f"{f['not_rejoined']} ({f['in_progress_at_end']})"),
        ("faults with an error / not injected", f"{f['errors']} / {f['not_injected']}"),
        ("detection s, kill p50 / p99 / max", delay_text(d["detect_kill"])),
        ("detection s, freeze p50 / p99 / max", delay_text(d["detect_freeze"])),
        ("rejoin s, restart p50 / p99 / max", delay_text(d["rejoin_kill"])),
        ("rejoin s, cont p50 / p99 / max", delay_text(d["rejoin_freeze"])),
        ("(polls) detection s, kill", delay_text(d["detect_poll_kill"])),
        ("(polls) detection s, freeze", delay_text(d["detect_poll_freeze"])),
        ("(polls) rejoin s, restart", delay_text(d["rejoin_poll_kill"])),
        ("(polls) rejoin s, cont", delay_text(d["rejoin_poll_freeze"])),
        ("/dev/shm files after / new / new unheld", f"{left['shm_files']} / {len(left['shm_new'])} / {len(left['shm_new_unheld'])}"),
        ("processes of the run left", len(left["processes_ours"])),
        ("swarm processes on the machine after", ", ".join(f"{k} {v}" for k, v in sorted(left["processes_machine"].items())) or "0"),
        ("campaign wall s (faults s)", f"{r['campaign_wall_s']} ({r['faults_wall_s']})"),
        ("machine", f"{m['nproc']} x {m['cpu_model']}; load avg {fmt(m.get('load_avg_1min_mean'), 2)} mean, "
                    f"{fmt(m.get('load_avg_1min_max'), 2)} max; busy {fmt(m.get('busy_pct'), 0)} %, steal {fmt(m.get('steal_pct'), 1)} %"),
    ]
    return rows


def write_outputs(report, out, name="campaign"):
    with open(os.path.join(out, f"{name}.json"), "w") as f:
        json.dump(report, f, indent=1)
    rows = table_rows(report) + [tuple(r) for r in report.get("extra_rows", [])]
    with open(os.path.join(out, f"{name}.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["metric", "value"])
        w.writerows(rows)
    if report["episodes"]:
        with open(os.path.join(out, "faults.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(report["episodes"][0].keys()))
            w.writeheader()
            w.writerows(report["episodes"])
    width = max(len(k) for k, _ in rows)
    print("\n".join(f"{k:<{width}}  {v}" for k, v in rows))
    for note in report["notes"][:10]:
        print("note:", note)
    for line in report["survival"]["world_log_tail"]:
        print("world.log:", line)


def add_run_arguments(p):
    """Flags passed through to `swarm run`, and how the campaign watches the run."""
    p.add_argument("--mode", choices=["lockstep", "realtime"], help="swarm run --mode")
    p.add_argument("--duration", type=float, help="swarm run --duration (simulated s; make it long enough)")
    p.add_argument("--transport", help="swarm run --transport (default: the swarm's, udp)")
    p.add_argument("--seed", type=int, help="swarm run --seed (the scenario's random seed)")
    p.add_argument("--discovery", help="swarm run --discovery")
    p.add_argument("--startup-timeout", type=float, help="swarm run --startup-timeout")
    p.add_argument("--bin-dir", default=os.path.join(ROOT, "build", "bin"), help="directory of swarm, swarm_world, swarm_agent")
    p.add_argument("--out", help="output directory (default: a new /tmp/swarm-campaign-*)")
    p.add_argument("--poll", type=float, default=0.05, help="status poll period, s (0.05)")
    p.add_argument("--stall", type=float, default=2.0, help="a wall gap between ticks longer than this is a stall, s (2)")
    p.add_argument("--wait-timeout", type=float, default=300.0, help="s to wait for the run to tick with every robot alive")
    p.add_argument("--exit-timeout", type=float, default=600.0, help="s to wait for swarm run to exit at the end")
    p.add_argument("--via-cli", action="store_true", help="run `swarm status/kill/...` for every request")
    p.add_argument("--scale-agents", type=int, help="instead of SCENARIO, bench/scale.py's scenario of N agents")
    p.add_argument("--liveliness", type=float, default=1.0, help="liveliness_timeout of the --scale-agents scenario, s (1)")


def add_fault_arguments(p, plan=True):
    if plan:  # the soak kills until its run ends
        p.add_argument("--freezes", type=int, default=100, help="SIGSTOP/SIGCONT faults (100)")
        p.add_argument("--kills", type=int, default=20, help="SIGKILL faults, each restarted (20)")
    p.add_argument("--freeze-min", type=float, default=0.2, help="shortest freeze, s (0.2)")
    p.add_argument("--freeze-max", type=float, default=5.0, help="longest freeze, s (5)")
    p.add_argument("--rate", type=float, default=2.0, help="faults started per second, Poisson (2)")
    p.add_argument("--max-concurrent", type=int, default=3, help="robots in a fault at once, at most (3)")
    p.add_argument("--restart-min", type=float, default=0.0, help="restart this long after the world marks a killed robot dead, at least, s (0)")
    p.add_argument("--restart-max", type=float, default=1.0, help="... and at most, s (1)")
    p.add_argument("--detect-timeout", type=float, default=15.0, help="restart a killed robot the world has not marked dead after this, s (15)")
    p.add_argument("--rejoin-timeout", type=float, default=60.0, help="give up waiting for a robot to be alive again after this, s (60)")
    p.add_argument("--settle-poll", type=float, default=0.3, help="a resumed robot is over once alive in a poll this long after, s (0.3)")
    p.add_argument("--settle", type=float, default=3.0, help="s to let the swarm run after the last fault before ending it (3)")
    p.add_argument("--end", choices=["interrupt", "wait"], default="interrupt",
                   help="after the faults: stop the run with SIGINT (default) or wait for its duration")
    p.add_argument("--seed-faults", type=int, default=1, help="seed of the fault draws (1)")
    p.add_argument("--signal-direct", action="store_true", help="SIGSTOP/SIGCONT the agent's pid directly")


def prepare(args, prefix):
    if args.out is None:
        args.out = f"/tmp/swarm-{prefix}-{time.strftime('%Y%m%d-%H%M%S')}"
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    if not os.access(os.path.join(args.bin_dir, "swarm"), os.X_OK):
        raise SystemExit(f"{prefix}: {args.bin_dir}/swarm not found (build it, or pass --bin-dir)")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    p.add_argument("scenario", nargs="?", help="scenario file (.argos)")
    add_run_arguments(p)
    add_fault_arguments(p)
    args = p.parse_args()
    args.soak = False
    if (args.scenario is None) == (args.scale_agents is None):
        p.error("give a SCENARIO or --scale-agents N")
    if args.freezes < 0 or args.kills < 0 or args.rate <= 0 or args.max_concurrent < 1 or args.freeze_min > args.freeze_max:
        p.error("--freezes/--kills >= 0, --rate > 0, --max-concurrent >= 1, --freeze-min <= --freeze-max")
    out = prepare(args, "campaign")
    scenario = args.scenario
    if args.scale_agents:
        scenario = write_scale_scenario(os.path.join(out, f"scale_{args.scale_agents}.argos"), args.scale_agents,
                                        args.duration or 600, args.mode or "realtime", args.seed or 124, args.liveliness)
    campaign = Campaign(args, os.path.abspath(scenario), out)
    plan = ["freeze"] * args.freezes + ["kill"] * args.kills
    campaign.rng.shuffle(plan)
    announce = (f"{args.freezes} freezes and {args.kills} kills at {args.rate}/s, at most {args.max_concurrent} at once")
    if not campaign.execute(plan, announce):
        return 1
    report = campaign.analyse()
    write_outputs(report, out)
    print(f"results in {out}", file=sys.stderr)
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
