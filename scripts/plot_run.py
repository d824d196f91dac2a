#!/usr/bin/python3
"""Plot one swarmform simulation run (in the style of Woo 2008, Figs. 5/6, 10/11).

Usage:  scripts/plot_run.py RUN_DIR

Reads RUN_DIR/{agents.csv, leaders.csv, summary.json} and writes
RUN_DIR/trajectories.png (x-y paths and formation snapshots) and
RUN_DIR/errors.png (|e_l|, |e_theta|, pos_err per agent, log scale), and for
surveillance runs RUN_DIR/surveillance.png (target, UAVs and their sensor
footprints as in Figs. 16/17; who sees the target over time; speeds vs the band).
3D runs (summary.json "model": "3d"): trajectories.png is the top view (x-y),
side.png the side view (t-z and horizontal distance travelled vs z), errors.png
|E_x|, |E_y|, |E_z| and pos_err per agent, log scale.

Importable: plot_run(run_dir, extra_artists=None) returns the written paths;
load_run(run_dir) returns the parsed data for reuse by other plotters.
"""
import json
import os
import re
import sys
import warnings

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AGENT_COLS = ["t", "agent", "x", "y", "theta", "v", "omega", "u",
              "e_l", "e_theta", "pos_err"]          # 'mode' is not needed
LEADER_COLS = ["t", "vl1_x", "vl1_y", "vl2_x", "vl2_y"]
AGENT_COLS_3D = ["t", "agent", "x", "y", "z", "theta", "phi", "v", "omega",
                 "tau", "u", "ex", "ey", "ez", "pos_err"]
LEADER_COLS_3D = LEADER_COLS + ["vl1_z", "vl2_z"]
SUMMARY_KEYS = ["scenario", "tolerance", "formation_changes"]
LOG_FLOOR = 1e-12       # zeros are clipped to this on the log-scale plots
MAX_ROWS = 12           # above this many agents the error plot is overlaid


class RunDataError(Exception):
    """An input file is missing or malformed (message names the file)."""


def _read_csv(path, cols):
    """Return {col: float array} for the named columns of a numeric CSV."""
    if not os.path.isfile(path):
        raise RunDataError(f"{path}: file not found")
    with open(path, newline="") as f:
        header = [h.strip() for h in f.readline().strip().split(",")]
    missing = [c for c in cols if c not in header]
    if missing:
        raise RunDataError(f"{path}: missing column(s) {', '.join(missing)} "
                           f"(header: {','.join(header)})")
    idx = [header.index(c) for c in cols]
    try:
        # np.loadtxt is C-accelerated (numpy >= 1.23); usecols skips the
        # non-numeric 'mode' column. ndmin=2 keeps a single row 2-D.
        with warnings.catch_warnings():   # empty file: we raise below instead
            warnings.simplefilter("ignore", UserWarning)
            arr = np.loadtxt(path, delimiter=",", skiprows=1, usecols=idx,
                             ndmin=2, dtype=float)
    except ValueError as e:
        # Report file line numbers. numpy 1.24 counts data rows after the
        # header from 0 in conversion errors but from 1 in field-count errors.
        off = 2 if "could not convert" in str(e) else 1
        msg = re.sub(r"at row (\d+)",
                     lambda m: f"at line {int(m.group(1)) + off}", str(e))
        raise RunDataError(f"{path}: malformed data: {msg}") from None
    if arr.shape[0] == 0:
        raise RunDataError(f"{path}: no data rows")
    return {c: arr[:, i] for i, c in enumerate(cols)}


def load_run(run_dir):
    """Parse a run directory. Returns a dict with keys 'summary', 'leaders'
    (column dict), 'agents' ({id: column dict}, time-ordered) and 'ids'."""
    spath = os.path.join(run_dir, "summary.json")
    if not os.path.isfile(spath):
        raise RunDataError(f"{spath}: file not found")
    try:
        with open(spath) as f:
            summary = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise RunDataError(f"{spath}: invalid JSON: {e}") from None
    if not isinstance(summary, dict):
        raise RunDataError(f"{spath}: top level is not an object")
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise RunDataError(f"{spath}: missing key(s) {', '.join(missing)}")
    try:
        changes = [(float(c["t"]), str(c["formation"]))
                   for c in summary["formation_changes"]]
        tol = float(summary["tolerance"])
    except (TypeError, KeyError, ValueError) as e:
        raise RunDataError(f"{spath}: malformed tolerance/formation_changes:"
                           f" {e!r}") from None

    three_d = summary.get("model", "2d") == "3d"
    a = _read_csv(os.path.join(run_dir, "agents.csv"),
                  AGENT_COLS_3D if three_d else AGENT_COLS)
    leaders = _read_csv(os.path.join(run_dir, "leaders.csv"),
                        LEADER_COLS_3D if three_d else LEADER_COLS)
    ids = np.unique(a["agent"]).astype(int)
    agents = {}
    for i in ids:
        m = a["agent"] == i      # rows are sorted by t, so each slice is too
        agents[i] = {c: v[m] for c, v in a.items()}
    return {"summary": summary, "scenario": str(summary["scenario"]),
            "tolerance": tol, "changes": changes, "leaders": leaders,
            "agents": agents, "ids": list(ids), "three_d": three_d}


def _colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "turbo")
    return [cmap(k if n <= 10 else k / max(n - 1, 1)) for k in range(n)]


def _snapshot(ax, data, k, color, label, ms, z):
    """Draw agent positions at sample index k (or time, if k is a float) as
    markers plus the closed polygon joining them in id order."""
    pts = []
    for i in data["ids"]:
        ag = data["agents"][i]
        j = k if isinstance(k, int) else \
            min(np.searchsorted(ag["t"], k), len(ag["t"]) - 1)
        pts.append((ag["x"][j], ag["y"][j]))
    pts = np.array(pts + pts[:1])
    ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=1.0, zorder=z)
    ax.plot(pts[:-1, 0], pts[:-1, 1], "o", color=color, ms=ms, label=label,
            zorder=z + 0.1)


def plot_trajectories(data, out, extra_artists=None):
    ids, n = data["ids"], len(data["ids"])
    fig, ax = plt.subplots(figsize=(9, 7))
    for i, c in zip(ids, _colors(n)):
        ag = data["agents"][i]
        ax.plot(ag["x"], ag["y"], "-", color=c, lw=0.8,
                label=f"agent {i}" if n <= MAX_ROWS else None)
    L = data["leaders"]
    for name, col, kx, ky in (("VL1", "red", "vl1_x", "vl1_y"),
                              ("VL2", "blue", "vl2_x", "vl2_y")):
        ax.plot(L[kx], L[ky], "-", color=col, lw=1.2, label=name)
        ax.plot(L[kx][[0, -1]], L[ky][[0, -1]], "o", mfc="none", mec=col,
                ms=9, mew=1.5)
    _snapshot(ax, data, 0, "0.65", "initial", 5, 3)
    for t, form in data["changes"]:
        if t > 0:   # configuration reached just as the reshape is commanded
            _snapshot(ax, data, float(t), "0.45", f"t={t:g} s (-> {form})",
                      4, 4)
    _snapshot(ax, data, -1, "black", "final", 5, 5)
    for f in (extra_artists or []):
        f(ax, data)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(data["scenario"] + (" (top view)" if data.get("three_d") else ""))
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
              frameon=False)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def plot_side(data, out):
    """3D runs: altitude over time, and altitude over the horizontal distance
    each agent (and VL1) has travelled: the climb seen from the side."""
    ids, n = data["ids"], len(data["ids"])
    fig, (ax_t, ax_s) = plt.subplots(1, 2, figsize=(13, 5))
    L = data["leaders"]

    def travelled(x, y):
        return np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))

    for i, c in zip(ids, _colors(n)):
        ag = data["agents"][i]
        label = f"agent {i}" if n <= MAX_ROWS else None
        ax_t.plot(ag["t"], ag["z"], "-", color=c, lw=0.9, label=label)
        ax_s.plot(travelled(ag["x"], ag["y"]), ag["z"], "-", color=c, lw=0.9)
    ax_t.plot(L["t"], L["vl1_z"], "--", color="red", lw=1.2, label="VL1 (= VL2) altitude")
    ax_s.plot(travelled(L["vl1_x"], L["vl1_y"]), L["vl1_z"], "--", color="red", lw=1.2)
    for t, form in data["changes"]:
        if t > 0:
            ax_t.axvline(t, color="0.4", ls="--", lw=0.8)
            ax_t.text(t, 1.0, f" {form}", transform=ax_t.get_xaxis_transform(),
                      va="bottom", ha="left", fontsize=7, color="0.3")
    ax_t.set_xlabel("t (s)")
    ax_t.set_ylabel("z (m)")
    ax_t.set_title("side view: altitude over time")
    ax_s.set_xlabel("horizontal distance travelled (m)")
    ax_s.set_ylabel("z (m)")
    ax_s.set_title("side view: altitude along the path")
    for ax in (ax_t, ax_s):
        ax.grid(True, lw=0.3, alpha=0.5)
    ax_t.legend(loc="upper left", fontsize=7, frameon=False)
    fig.suptitle(data["scenario"], fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


# Events of a realtime DDS run (summary.json "events", also events.csv), marked on the
# time plots: (color, label).
EVENT_MARKS = {"agent_lost": ("tab:red", "lost {agent}"),
               "agent_joined": ("tab:green", "joined {agent}"),
               "agent_leaving": ("tab:orange", "leaving {agent}"),
               "leader_lost": ("tab:purple", "leader lost"),
               "leader_back": ("tab:purple", "leader back"),
               "replan": ("0.4", "re-plan")}


def mark_events(ax, data, label=True):
    """Dotted lines at the run's events (agents lost, joined, re-plans, the leader)."""
    for e in data["summary"].get("events") or []:
        style = EVENT_MARKS.get(e.get("event"))
        if style is None or not isinstance(e.get("t"), (int, float)):
            continue
        color, text = style
        ax.axvline(e["t"], color=color, ls=":", lw=0.9)
        if label:
            ax.text(e["t"], 0.0, " " + text.format(agent=e.get("agent", "")),
                    transform=ax.get_xaxis_transform(), va="bottom", ha="left", fontsize=6,
                    color=color, rotation=90)


def plot_errors(data, out):
    ids, n = data["ids"], len(data["ids"])
    overlay = n > MAX_ROWS
    rows = 1 if overlay else n
    if data.get("three_d"):
        cols = (("ex", "|E_x| (m)"), ("ey", "|E_y| (m)"), ("ez", "|E_z| (m)"),
                ("pos_err", "pos_err = |E| (m)"))
    else:
        cols = (("e_l", "|e_l| (m$^2$)"), ("e_theta", "|e_theta| (rad)"),
                ("pos_err", "pos_err (m)"))
    fig, axes = plt.subplots(rows, len(cols), sharex=True, squeeze=False,
                             figsize=(4 * len(cols), 2.4 if overlay else 1.1 * n + 0.9))
    reshapes = [(t, f) for t, f in data["changes"] if t > 0]
    for r, (i, c) in enumerate(zip(ids, _colors(n))):
        ag = data["agents"][i]
        row = axes[0 if overlay else r]
        for ax, (key, _) in zip(row, cols):
            ax.semilogy(ag["t"], np.maximum(np.abs(ag[key]), LOG_FLOOR),
                        color=c, lw=0.5 if overlay else 0.9)
        if not overlay:
            row[0].set_ylabel(f"agent {i}", fontsize=9)
    for r, row in enumerate(axes):
        row[len(cols) - 1].axhline(data["tolerance"], color="k", ls=":", lw=1.0)
        for ax in row:
            ax.tick_params(which="both", labelsize=7)
            ax.grid(True, which="major", lw=0.3, alpha=0.5)
            mark_events(ax, data, label=r == len(axes) - 1)
            for t, form in reshapes:
                ax.axvline(t, color="0.4", ls="--", lw=0.8)
                if r == 0:  # label reshape lines once, along the top edge
                    ax.text(t, 1.0, f" {form}", transform=ax.get_xaxis_transform(),
                            va="bottom", ha="left", fontsize=7, color="0.3")
    for ax, (_, title) in zip(axes[0], cols):
        ax.set_title(title, fontsize=10, pad=12 if reshapes else 6)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    if overlay:
        axes[0][0].set_ylabel(f"all {n} agents", fontsize=9)
    fig.suptitle(f"{data['scenario']}: tracking errors "
                 f"(tolerance {data['tolerance']:g} m dotted)", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def _footprint(x, y, heading, sensor, n=24):
    """The annular sector of eq. 4.6: axis at heading + pi/2, half-angle gamma/2."""
    axis = heading + np.pi / 2
    a = np.linspace(axis - sensor["gamma"] / 2, axis + sensor["gamma"] / 2, n)
    outer = np.c_[x + sensor["l_max"] * np.cos(a), y + sensor["l_max"] * np.sin(a)]
    inner = np.c_[x + sensor["l_min"] * np.cos(a[::-1]), y + sensor["l_min"] * np.sin(a[::-1])]
    return np.vstack([outer, inner, outer[:1]])


def plot_surveillance(data, run_dir, out):
    sv = data["summary"]["surveillance"]
    sensor = sv["sensor"]
    ids, n = data["ids"], len(data["ids"])
    colors = _colors(n)
    detected = _read_csv(os.path.join(run_dir, "agents.csv"), ["t", "agent", "detected"])
    fig = plt.figure(figsize=(13, 6.5))
    ax = fig.add_subplot(1, 2, 1)
    L = data["leaders"]
    ax.plot(L["vl1_x"], L["vl1_y"], "-", color="red", lw=1.5, label="target (VL1)")
    for i, c in zip(ids, colors):
        ag = data["agents"][i]
        ax.plot(ag["x"], ag["y"], "-", color=c, lw=0.5, alpha=0.7,
                label=f"UAV {i}" if n <= MAX_ROWS else None)
    t_end = L["t"][-1]
    for frac, alpha in ((0.0, 0.15), (0.5, 0.22), (1.0, 0.3)):
        t = frac * t_end
        k = min(np.searchsorted(L["t"], t), len(L["t"]) - 1)
        ax.plot(L["vl1_x"][k], L["vl1_y"][k], "*", color="red", ms=12, zorder=6)
        for i, c in zip(ids, colors):
            ag = data["agents"][i]
            j = min(np.searchsorted(ag["t"], t), len(ag["t"]) - 1)
            poly = _footprint(ag["x"][j], ag["y"][j], ag["theta"][j], sensor)
            ax.fill(poly[:, 0], poly[:, 1], color=c, alpha=alpha, lw=0)
            ax.plot(ag["x"][j], ag["y"][j], "^", color=c, ms=6, zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{data['scenario']}: {n} UAVs, case {sv['case']}, N* = {sv['n_star']}",
                 fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="best")

    ax2 = fig.add_subplot(2, 2, 2)
    ts = np.unique(detected["t"])
    seen = np.zeros(len(ts))
    idx = np.searchsorted(ts, detected["t"])
    np.add.at(seen, idx, detected["detected"])
    ax2.step(ts, seen, where="post", color="k", lw=0.8)
    ax2.fill_between(ts, 0, seen, step="post", color="tab:green", alpha=0.3)
    ax2.set_ylabel("UAVs seeing the target", fontsize=9)
    ax2.set_title(f"coverage {sv['coverage']:.4f}, longest gap {sv['longest_gap_s']:.2f} s",
                  fontsize=10)
    ax2.grid(True, lw=0.3, alpha=0.5)
    mark_events(ax2, data)
    ax3 = fig.add_subplot(2, 2, 4, sharex=ax2)
    mark_events(ax3, data, label=False)
    for i, c in zip(ids, colors):
        ag = data["agents"][i]
        ax3.plot(ag["t"], ag["v"], color=c, lw=0.8)
    for v in (sv["v_min"], sv["v_max"]):
        ax3.axhline(v, color="k", ls=":", lw=1.0)
    ax3.set_xlabel("t (s)")
    ax3.set_ylabel("speed (m/s)", fontsize=9)
    ax3.set_title(f"speeds in [{sv['min_speed']:.3f}, {sv['max_speed']:.3f}] m/s, "
                  f"{sv['speed_breach_ticks']} agent-ticks outside the band", fontsize=9)
    ax3.grid(True, lw=0.3, alpha=0.5)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def plot_run(run_dir, extra_artists=None):
    """Write trajectories.png and errors.png into run_dir; return their paths.
    extra_artists: a callable f(ax, data), or a list of them, called on the
    trajectory axes (after the standard layers) to add e.g. sensor footprints."""
    if callable(extra_artists):
        extra_artists = [extra_artists]
    data = load_run(run_dir)
    traj = os.path.join(run_dir, "trajectories.png")
    err = os.path.join(run_dir, "errors.png")
    plot_trajectories(data, traj, extra_artists)
    plot_errors(data, err)
    written = [traj, err]
    if data.get("three_d"):
        side = os.path.join(run_dir, "side.png")
        plot_side(data, side)
        written = [traj, side, err]
    if "surveillance" in data["summary"]:
        surv = os.path.join(run_dir, "surveillance.png")
        plot_surveillance(data, run_dir, surv)
        written.append(surv)
    return written


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    if not os.path.isdir(argv[1]):
        print(f"plot_run.py: error: {argv[1]}: not a directory", file=sys.stderr)
        return 1
    try:
        for p in plot_run(argv[1]):
            print(p)
    except RunDataError as e:
        print(f"plot_run.py: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
