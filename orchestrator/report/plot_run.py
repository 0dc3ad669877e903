#!/usr/bin/python3
"""Draws a finished run's plots: `plot_run.py DIR` reads DIR/poses.csv, DIR/metrics.csv and DIR/summary.json
(docs/output.md) and writes

  DIR/trajectories.png     top view: every robot's path, start (hollow) and end (filled, with heading) poses,
                           foot-bots and eye-bots in two colour families, the arena's bounds and walls;
  DIR/formation_error.png  each formation group's error metrics over time (log scale), their convergence
                           thresholds dashed, the convergence time marked; foot-bot collisions;
  DIR/altitude.png         the eye-bots' altitude over time, with each circle group's target altitude.

`swarm report DIR` runs it with Debian's /usr/bin/python3 and python3-matplotlib. Standard library and
matplotlib only. Any failure is one line on stderr, "swarm: error: ...", and exit status 1.
"""
import csv
import json
import math
import os
import sys


def fail(message):
    print("swarm: error: " + message, file=sys.stderr)
    sys.exit(1)


try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle
    from matplotlib.ticker import MaxNLocator
except ImportError:
    fail(f"matplotlib is not installed for {sys.executable or 'python3'} (apt-get install python3-matplotlib)")


# Which metrics of a group are plotted, in order; those with a threshold in summary.json get it dashed.
PLOTTED = {
    "line": ["rms_distance", "max_spacing_error"],
    "circle": ["radius_error", "radius_spread", "max_gap_error_deg", "max_altitude_error"],
    "lattice": ["link_error", "loose_fraction"],
    "leader": ["max_link_error", "detached_fraction"],
}
UNITS = {
    "rms_distance": "m",
    "max_spacing_error": "fraction of d0",
    "radius_error": "fraction of target",
    "radius_spread": "fraction of radius",
    "max_gap_error_deg": "deg",
    "max_altitude_error": "m",
    "link_error": "fraction of d0",
    "loose_fraction": "of robots, < 2 links",
    "max_link_error": "fraction of d0",
    "detached_fraction": "of followers",
}
LINEAR = set()  # metrics drawn on a linear axis (none at present)


def read_poses(path):
    robots = {}  # id -> dict(kind, t, x, y, z, yaw, alive)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != ["time", "tick", "robot", "kind", "x", "y", "z", "yaw", "alive"]:
            raise ValueError(f"{path}: unexpected header")
        for line, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != 9:
                raise ValueError(f"{path}:{line}: expected 9 fields")
            r = robots.setdefault(row[2], {"kind": row[3], "t": [], "x": [], "y": [], "z": [], "yaw": [], "alive": []})
            try:
                r["t"].append(float(row[0]))
                r["x"].append(float(row[4]))
                r["y"].append(float(row[5]))
                r["z"].append(float(row[6]))
                r["yaw"].append(float(row[7]))
            except ValueError:
                raise ValueError(f"{path}:{line}: malformed number") from None
            r["alive"].append(row[8] == "1")
    return robots


def read_metrics(path):
    series = {}  # group -> metric -> ([t], [v])
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != ["time", "tick", "group", "metric", "value"]:
            raise ValueError(f"{path}: unexpected header")
        for line, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != 5:
                raise ValueError(f"{path}:{line}: expected 5 fields")
            try:
                t, v = float(row[0]), float(row[4])
            except ValueError:
                raise ValueError(f"{path}:{line}: malformed number") from None
            ts, vs = series.setdefault(row[2], {}).setdefault(row[3], ([], []))
            ts.append(t)
            vs.append(v)
    return series


def title_of(summary):
    scenario = os.path.basename(str(summary.get("scenario", "?")))
    return f"{scenario}  seed {summary.get('seed', '?')}  {summary.get('mode', '')}"


def palette(cmap_name, n):
    cmap = plt.get_cmap(cmap_name)
    return [cmap(0.45 + 0.5 * i / max(1, n - 1)) for i in range(n)]


def draw_box(ax, box):
    cx, cy = box["position"][0], box["position"][1]
    sx, sy = box["size"][0] / 2, box["size"][1] / 2
    c, s = math.cos(box.get("yaw", 0.0)), math.sin(box.get("yaw", 0.0))
    corners = [(cx + c * dx - s * dy, cy + s * dx + c * dy) for dx, dy in ((-sx, -sy), (sx, -sy), (sx, sy), (-sx, sy))]
    ax.add_patch(Polygon(corners, closed=True, facecolor="0.55", edgecolor="0.3", linewidth=0.8, zorder=1))


def plot_trajectories(robots, summary, path):
    fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
    arena = summary.get("arena")
    if arena:
        size, center = arena["size"], arena["center"]
        ax.add_patch(Rectangle((center[0] - size[0] / 2, center[1] - size[1] / 2), size[0], size[1], fill=False,
                               linestyle=":", edgecolor="0.5", linewidth=1.0, zorder=0))
        for box in arena.get("boxes", []):
            draw_box(ax, box)
        for cylinder in arena.get("cylinders", []):
            ax.add_patch(Circle((cylinder["position"][0], cylinder["position"][1]), cylinder["radius"],
                                facecolor="0.55", edgecolor="0.3", linewidth=0.8, zorder=1))
    foot = sorted(r for r in robots if robots[r]["kind"] == "foot-bot")
    eye = sorted(r for r in robots if robots[r]["kind"] == "eye-bot")
    styles = {
        "foot-bot": dict(colors=palette("Blues", len(foot)), line="-", start="o", end="o", size=8),
        "eye-bot": dict(colors=palette("Oranges", len(eye)), line="--", start="s", end="^", size=9),
    }
    for ids, kind in ((foot, "foot-bot"), (eye, "eye-bot")):
        style = styles[kind]
        for i, rid in enumerate(ids):
            r = robots[rid]
            color = style["colors"][i]
            ax.plot(r["x"], r["y"], style["line"], color=color, linewidth=1.2, zorder=2,
                    label=f"{kind}s" if i == 0 else None)
            ax.plot(r["x"][0], r["y"][0], style["start"], markersize=style["size"], markerfacecolor="white",
                    markeredgecolor=color, markeredgewidth=1.5, zorder=3)
            ax.plot(r["x"][-1], r["y"][-1], style["end"], markersize=style["size"], color=color, zorder=4,
                    markeredgecolor="black" if r["alive"][-1] else "red")
            yaw = r["yaw"][-1]
            ax.annotate("", xy=(r["x"][-1] + 0.25 * math.cos(yaw), r["y"][-1] + 0.25 * math.sin(yaw)),
                        xytext=(r["x"][-1], r["y"][-1]), arrowprops=dict(arrowstyle="->", color=color), zorder=4)
            ax.annotate(rid, (r["x"][-1], r["y"][-1]), textcoords="offset points", xytext=(6, 6), fontsize=8)
    # Marker legend: start vs end.
    ax.plot([], [], "o", markerfacecolor="white", markeredgecolor="0.3", label="start")
    ax.plot([], [], "o", color="0.3", label="end (arrow: heading; red edge: dead)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Trajectories (top view)  " + title_of(summary))
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_formation_error(metrics, summary, path):
    formation = summary.get("formation", {})
    panels = []  # (group, entry, metric)
    for group in sorted(formation):
        entry = formation[group]
        for metric in PLOTTED.get(entry.get("formation"), []):
            if metric in metrics.get(group, {}):
                panels.append((group, entry, metric))
    contacts = metrics.get("foot-bots", {}).get("collisions")
    rows = len(panels) + (1 if contacts else 0)
    fig, axes = plt.subplots(max(rows, 1), 1, figsize=(9, 1.9 * max(rows, 1) + 0.8), dpi=100, sharex=True,
                             squeeze=False)
    axes = [a[0] for a in axes]
    if rows == 0:
        axes[0].text(0.5, 0.5, "no formation group in this run", ha="center", va="center",
                     transform=axes[0].transAxes)
    for ax, (group, entry, metric) in zip(axes, panels):
        ts, vs = metrics[group][metric]
        threshold = entry.get("convergence_thresholds", {}).get(metric)
        if metric in LINEAR:
            ax.plot(ts, vs, color="C0", linewidth=1.2)
            ax.set_ylim(-0.05, 1.05)
        else:
            floor = (threshold if threshold else max(max(vs, default=1.0), 1e-9)) * 1e-3
            ax.semilogy(ts, [max(v, floor) for v in vs], color="C0", linewidth=1.2)
        if threshold is not None:
            ax.axhline(threshold, color="C3", linestyle="--", linewidth=1.0, label=f"threshold {threshold:g}")
        converged = entry.get("convergence_time")
        if converged is not None:
            ax.axvline(converged, color="C2", linestyle=":", linewidth=1.5, label=f"converged at {converged:.1f} s")
        elif "convergence_time" in entry:
            ax.text(0.99, 0.92, "never converged", ha="right", va="top", color="C3", transform=ax.transAxes,
                    fontsize=8)
        if metric == "max_spacing_error" and entry.get("overshoot") is not None:
            ax.text(0.99, 0.08, f"after entering the band at {entry['band_entry_time']:.1f} s: overshoot "
                    f"{entry['overshoot']:.3f}, rebound {entry.get('rebound', float('nan')):.3f}",
                    ha="right", va="bottom", fontsize=8, transform=ax.transAxes)
        ax.set_ylabel(f"{metric}\n({UNITS.get(metric, '')})", fontsize=8)
        ax.set_title(f"{group} ({entry.get('formation')})", fontsize=9, loc="left")
        ax.grid(True, which="both", linewidth=0.3)
        ax.legend(loc="upper right", fontsize=7)
    if contacts:
        ax = axes[len(panels)]
        ts, vs = contacts
        ax.step(ts, vs, where="post", color="C1", linewidth=1.2)
        ax.set_ylim(-0.2, max(vs, default=0) + 1)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel("collisions\n(cumulative)", fontsize=8)
        distance = summary.get("foot_bot_contacts", {}).get("distance")
        ax.set_title("foot-bots: new contacts" + (f" (centres closer than {distance:g} m)" if distance else ""),
                     fontsize=9, loc="left")
        ax.grid(True, linewidth=0.3)
    axes[-1].set_xlabel("simulated time (s)")
    fig.suptitle("Formation error  " + title_of(summary) +
                 "\n(log scale; values under 1/1000 of the threshold drawn at 1/1000)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_altitude(robots, summary, path):
    fig, ax = plt.subplots(figsize=(9, 4), dpi=100)
    eye = sorted(r for r in robots if robots[r]["kind"] == "eye-bot")
    for color, rid in zip(palette("Oranges", len(eye)), eye):
        ax.plot(robots[rid]["t"], robots[rid]["z"], color=color, linewidth=1.2, label=rid)
    targets = sorted({e["target_altitude"] for e in summary.get("formation", {}).values() if "target_altitude" in e})
    for target in targets:
        ax.axhline(target, color="C3", linestyle="--", linewidth=1.0, label=f"target {target:g} m")
    if not eye:
        ax.text(0.5, 0.5, "no eye-bots in this run", ha="center", va="center", transform=ax.transAxes)
    else:
        ax.legend(loc="lower right", fontsize=8)
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("z (m)")
    ax.set_title("Eye-bot altitude  " + title_of(summary), fontsize=10)
    ax.grid(True, linewidth=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        fail("usage: plot_run.py DIR")
    run_dir = argv[1]
    try:
        robots = read_poses(os.path.join(run_dir, "poses.csv"))
        metrics = read_metrics(os.path.join(run_dir, "metrics.csv"))
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"report: {e}")
    if not robots:
        fail(f"report: {run_dir}/poses.csv has no rows")
    try:
        plot_trajectories(robots, summary, os.path.join(run_dir, "trajectories.png"))
        plot_formation_error(metrics, summary, os.path.join(run_dir, "formation_error.png"))
        plot_altitude(robots, summary, os.path.join(run_dir, "altitude.png"))
    except Exception as e:  # one line, not a traceback: this is a user-facing command
        fail(f"report: drawing failed: {type(e).__name__}: {e}")


if __name__ == "__main__":
    main(sys.argv)
