"""Faults injected into a realtime run, and their score (issue #12).

A fault is a dict {t, action: kill | restart | stop, target: agent | leader | coordinator,
agent: K, for: S (stop)}: the scenario's `faults` (as `swarm-sim --describe` reads them) or a
`chaos_plan`. The launcher carries them out by PID and logs each to RUN_DIR/faults.csv
(t_planned, t_done, action, target, agent, pid, for); `score` reads that log with the
recording (events.csv, agents.csv, summary.json) and says, per fault, how long the swarm
took to notice it and to be back within tolerance, and the worst error meanwhile.
Standard library only.
"""

import csv
import json
import math
import random
from pathlib import Path

FAULTS_CSV = "faults.csv"
FAULT_FIELDS = ["t_planned", "t_done", "action", "target", "agent", "pid", "for"]

# The event of the recording each fault should cause (docs/processes.md, "Members: agents
# lost, joining, leaving (realtime)").
# A killed coordinator is noticed by nobody (the agents fly on with the slots they hold);
# its restart is the `coordinator_restarted` event, and the recording's gap is marked.
DETECTED_BY = {("kill", "agent"): "agent_lost", ("restart", "agent"): "agent_joined",
               ("stop", "agent"): "agent_lost", ("kill", "leader"): "leader_lost",
               ("restart", "leader"): "leader_back", ("stop", "leader"): "leader_lost",
               ("restart", "coordinator"): "coordinator_restarted"}


def describe(f):
    who = f"agent {f['agent']}" if f.get("target") == "agent" else f.get("target", "leader")
    extra = f" for {float(f['for']):g} s" if f.get("action") == "stop" else ""
    return f"{f['action']} {who}{extra}"


def chaos_plan(seed, n_agents, t_from, t_to, count=3):
    """`count` random faults in [t_from, t_to) from `seed` (the same seed, the same plan):
    an agent killed and started again 4-8 s later, or the leader stopped for 1-3 s. Each
    lasts at most 8 s and they do not overlap, so each can be scored alone."""
    rng = random.Random(seed)
    plan, t = [], t_from
    span = max(t_to - t_from, 0.0)
    slot = span / max(count, 1)
    for i in range(count):
        start = t_from + i * slot + rng.uniform(0.0, max(slot - 9.0, 0.0))
        if start + 1.0 >= t_to:
            break
        if rng.random() < 0.7:
            k = rng.randint(1, n_agents)
            back = round(start + rng.uniform(4.0, 8.0), 2)
            plan.append({"t": round(start, 2), "action": "kill", "target": "agent", "agent": k})
            if back < t_to:
                plan.append({"t": back, "action": "restart", "target": "agent", "agent": k})
        else:
            plan.append({"t": round(start, 2), "action": "stop", "target": "leader",
                         "for": round(rng.uniform(1.0, 3.0), 2)})
        t = start
    return plan


def _read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except FileNotFoundError:
        return []


def _float(text, default=math.nan):
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


def score(run_dir):
    """The score of a run's faults: a dict with one entry per fault in faults.csv and the
    run's totals (recording complete, coverage); None if the run had no faults."""
    run_dir = Path(run_dir)
    done = _read_csv(run_dir / FAULTS_CSV)
    if not done:
        return None
    events = _read_csv(run_dir / "events.csv")
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        summary = {}
    tolerance = float(summary.get("tolerance", 1e-3))
    rows = []
    for r in _read_csv(run_dir / "agents.csv"):
        t, pos_err = _float(r.get("t")), _float(r.get("pos_err"))
        if math.isfinite(t):
            rows.append((t, int(r["agent"]), pos_err, r.get("mode", "")))
    rows.sort(key=lambda x: (x[0], x[1]))
    # The events in time order; who is out of the formation when follows from them (lost
    # or leaving until joined), applied as the rows' time passes them.
    changes = sorted((_float(e["t"]), e["event"], int(e.get("agent") or 0)) for e in events)

    ends = [_float(f["t_done"]) for f in done[1:]] + [math.inf]
    scored = []
    for f, t_next in zip(done, ends):
        t0 = _float(f["t_done"])
        key = (f["action"], f["target"])
        agent = int(f.get("agent") or 0)
        want = DETECTED_BY.get(key)
        detected = next((te for te, what, a in changes
                         if te >= t0 - 0.05 and what == want
                         and (f["target"] != "agent" or a == agent)), None)
        entry = {"t": t0, "fault": describe({"action": f["action"], "target": f["target"],
                                              "agent": agent, "for": f.get("for") or 0}),
                 "detect_s": None if detected is None else round(detected - t0, 3)}
        # Back within tolerance: after what the fault started (its re-plan, or the leader's
        # return), the first instant from which every member's latest row is within
        # tolerance, before the next fault.
        start = detected if detected is not None else t0
        if key[1] == "leader":
            back = next((te for te, what, _ in changes if te >= start and what == "leader_back"),
                        None)
            start = back if back is not None else start
        replan = next((te for te, what, _ in changes if te >= start and what == "replan"),
                      None) if key[1] == "agent" else None
        if replan is not None and replan < t_next:
            start = replan
        latest, worst, recovered = {}, 0.0, None
        out, k = set(), 0
        for t, a, e, mode in rows:
            if t >= t_next:
                break
            while k < len(changes) and changes[k][0] <= t:
                _, what, who = changes[k]
                k += 1
                if what in ("agent_lost", "agent_left", "agent_leaving"):
                    out.add(who)
                elif what == "agent_joined":
                    out.discard(who)
            latest[a] = e if math.isfinite(e) else math.inf
            if t < start:
                continue
            if a not in out:
                worst = max(worst, latest[a])
            inside = all(v < tolerance for m, v in latest.items() if m not in out)
            if inside and recovered is None:
                recovered = t
            elif not inside:
                recovered = None
        entry["recover_s"] = None if recovered is None else round(recovered - t0, 3)
        entry["worst_pos_err_m"] = worst
        scored.append(entry)
    recording = summary.get("recording") or {}
    missing = recording.get("missing_agent_steps")
    result = {
        "tolerance": tolerance,
        "faults": scored,
        # Every step of every live agent process present (the "nothing lost"),
        # outside the gaps a restarted coordinator marks (nobody recorded those);
        # leader samples that came late (a stopped leader's overdue ticks, published at once
        # when it continues) are left out of leaders.csv, and counted apart.
        "recording_complete": None if missing is None else missing == 0,
        "missing_agent_steps": missing,
        "late_leader_samples": recording.get("late_leader_samples"),
        "recording_gaps": recording.get("gaps", []),
    }
    sv = summary.get("surveillance")
    if sv:
        result["coverage"] = sv.get("coverage")
    return result


def format_score(s):
    lines = [f"faults (tolerance {s['tolerance']:g} m):",
             "      t  fault                       detected   back in tol.   worst pos_err"]
    for f in s["faults"]:
        det = "never" if f["detect_s"] is None else f"+{f['detect_s']:.2f} s"
        rec = "never" if f["recover_s"] is None else f"+{f['recover_s']:.2f} s"
        lines.append(f"  {f['t']:6.2f}  {f['fault']:26}  {det:>9}  {rec:>13}   "
                     f"{f['worst_pos_err_m']:.3e} m")
    if s.get("coverage") is not None:
        lines.append(f"  coverage {s['coverage']:.4f}")
    rc = s.get("recording_complete")
    lines.append("  recording: " + ("no summary to judge it" if rc is None else
                                    "every agent step present" if rc else
                                    f"INCOMPLETE ({s.get('missing_agent_steps')} agent steps "
                                    "missing)")
                 + (f"; {s['late_leader_samples']} late leader samples left out"
                    if s.get("late_leader_samples") else "")
                 + "".join(f"; not recorded from t = {_gap_time(g.get('start'))} to "
                           f"{_gap_time(g.get('end'))} (coordinator restarted)"
                           for g in s.get("recording_gaps") or []))
    return "\n".join(lines)


def _gap_time(t):
    return "?" if t is None else f"{float(t):.2f} s"


def write_score(run_dir):
    """Scores the run, writes RUN_DIR/faults.json and the score into summary.json
    ("faults"); returns the score (None without faults)."""
    run_dir = Path(run_dir)
    s = score(run_dir)
    if s is None:
        return None
    (run_dir / "faults.json").write_text(json.dumps(s, indent=2) + "\n")
    path = run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError):
        return s
    summary["faults"] = s
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=2) + "\n")
    tmp.replace(path)
    return s
