#!/usr/bin/python3
"""Multi-process tests of a swarm that loses and gains agents (ctest label `multiprocess`).

Issue #12: a realtime run re-plans its formation for the survivors when an agent is lost,
takes an agent back (`swarm add`), lets one leave (`swarm remove`), keeps a surveillance
target covered with a spare UAV, and a lockstep run that loses an agent ends, naming it.
Each test runs real processes on its own DDS domain, bounds every wait and stops every
process by PID. Run one: test_membership.py AgentLossTest
"""
import csv
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from test_swarm import CONFIG, COORDINATOR, SWARM, Run, read_rows, shortened  # noqa: E402
from test_swarm import runs, procfs  # noqa: E402


def domain_for(offset):
    # 10..99, the multi-process range of tests/support/test_domains.h; test_swarm.py uses
    # offsets 1..30, this file 40..49.
    return 10 + (os.getpid() * 7 + offset) % 90


def events_of(run):
    path = os.path.join(run.run_dir, "events.csv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def kill(test, pid):
    # By PID, and only the process the run recorded.
    test.assertTrue(procfs.alive(pid), "pid %d is not running" % pid)
    os.kill(pid, signal.SIGKILL)


def final_angles(run, ids):
    """Each agent's bearing from VL1 and distance at its last recorded row (the leaders'
    row nearest in time)."""
    leaders = [[float(v) for v in r] for r in read_rows(os.path.join(run.run_dir,
                                                                      "leaders.csv"))[1:]]
    last = {}
    for r in read_rows(os.path.join(run.run_dir, "agents.csv"))[1:]:
        last[int(r[1])] = (float(r[0]), float(r[2]), float(r[3]))
    out = {}
    for i in ids:
        t, x, y = last[i]
        vl = min(leaders, key=lambda row: abs(row[0] - t))
        out[i] = (math.atan2(y - vl[2], x - vl[1]), math.hypot(x - vl[1], y - vl[2]))
    return out


class AgentLossTest(unittest.TestCase):
    """Eight agents build a 20 m polygon at 20 Hz. Agent 3 is killed: the coordinator marks
    it lost and re-plans the polygon for seven (a new epoch), the survivors converge on
    seven even slots. `swarm add` starts agent 3 again: it rejoins in a new epoch and all
    eight converge. `swarm remove 5` takes agent 5 out: re-planned for seven, its process
    stopped. Every step is in events.csv."""

    def test_lost_agent_respaced_then_added_then_removed(self):
        scenario = shortened(self, "polygon30.yaml", "duration: 40", "duration: 300")
        run = Run(self, scenario, ["-n", "8", "--clock", "realtime", "--rate", "20"],
                  domain_for(40))
        pids = run.info["pids"]["agents"]
        try:
            converged = lambda s, n: (s["members"] == n and all(
                a.get("pos_err", 1e9) < 0.05 for a in s["agents"] if a["member"] == "member"))
            run.wait_for(lambda s: s["alive"] == 8 and converged(s, 8), 120,
                         "eight agents on the polygon")
            kill(self, pids["3"])
            lost = run.wait_for(lambda s: s["lost"] == [3] and s["pending_reshape"] is None
                                and s["leader"]["epoch"] >= 1, 20, "agent 3 lost, re-planned")
            self.assertEqual(lost["members"], 7)
            s = run.wait_for(lambda s: converged(s, 7) and all(
                a["epoch"] == s["leader"]["epoch"] for a in s["agents"]
                if a["member"] == "member"), 90, "seven survivors on the re-planned polygon")
            table = run.cli("status")
            self.assertIn("lost: 3", table.stdout)
            self.assertIn("no (lost)", table.stdout)
            replan_epoch = s["leader"]["epoch"]

            # Back in: the launcher starts agent 3 again; the coordinator hears it.
            out = subprocess.run([SWARM, "add", "--run-dir", run.run_dir], env=run.env,
                                 capture_output=True, text=True, timeout=30)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("agent 3 started", out.stdout + out.stderr)
            s = run.wait_for(lambda s: s["lost"] == [] and s["leader"]["epoch"] > replan_epoch
                             and converged(s, 8), 120, "agent 3 back, eight converged")
            run.info = runs.read_run(run.run_dir)
            self.assertNotEqual(run.info["pids"]["agents"]["3"], pids["3"])

            # Out: remove 5; it leaves, the seven others re-plan.
            out = subprocess.run([SWARM, "remove", "5", "--run-dir", run.run_dir],
                                 env=run.env, capture_output=True, text=True, timeout=60)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertTrue(run.wait_exit(pids["5"], 15), "agent 5 did not exit")
            s = run.wait_for(lambda s: converged(s, 7) and 5 not in [
                a["id"] for a in s["agents"] if a["member"] == "member"], 90,
                "seven agents after agent 5 left")
            # Lockstep-only and unknown removals are refused with the reason.
            out = run.cli("remove", "5")
            self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
            self.assertIn("not in the formation", out.stderr)
            out = run.cli("remove", "9")
            self.assertEqual(out.returncode, 2, out.stdout + out.stderr)
        finally:
            run.down()
        kinds = [(e["event"], int(e["agent"])) for e in events_of(run)]
        for want in (("agent_lost", 3), ("replan", 0), ("agent_joined", 3),
                     ("agent_leaving", 5), ("agent_left", 5)):
            self.assertIn(want, kinds)
        replans = [e for e in events_of(run) if e["event"] == "replan"]
        self.assertIn("polygon for 7 of 8 agents (circle)", replans[0]["detail"])
        # The survivors at the end: seven even slots on the 20 m circle.
        survivors = [i for i in range(1, 9) if i != 5]
        angles = final_angles(run, survivors)
        for i, (_, r) in angles.items():
            self.assertAlmostEqual(r, 20.0, delta=0.1, msg="agent %d at %.3f m" % (i, r))
        bearings = sorted(a for a, _ in angles.values())
        gaps = [b - a for a, b in zip(bearings, bearings[1:])] + [
            bearings[0] + 2 * math.pi - bearings[-1]]
        for g in gaps:
            self.assertAlmostEqual(g, 2 * math.pi / 7, delta=0.02, msg=str(gaps))
        with open(os.path.join(run.run_dir, "summary.json")) as f:
            summary = json.load(f)
        members = [a for a in summary["agents"] if a.get("member", True)]
        self.assertEqual(len(members), 7)


class SpareUavTest(unittest.TestCase):
    """Fig. 16 (its 60 s) with a spare (count: plan+1, seven UAVs for N* = 6) at 50 Hz:
    one UAV is killed 6 s in; the six survivors are re-spaced on the circle and the target
    stays covered (>= 0.99 of the run). Seven less one leave a hole of 2 x 51 degrees in the
    circle, wider than six even slots' 60: until the survivors have moved (their speed band
    bounds how fast) the target can slip through it once; after that, nothing."""

    def test_killed_uav_leaves_the_target_covered(self):
        scenario = shortened(self, "surveillance_fig16.yaml", "count: plan", "count: plan+1")
        run = Run(self, scenario, ["--clock", "realtime", "--rate", "50"], domain_for(41))
        try:
            self.assertEqual(len(run.info["pids"]["agents"]), 7)
            run.wait_for(lambda s: s["leader"] is not None and s["leader"]["t"] > 6, 60,
                         "6 s of the run")
            kill(self, run.info["pids"]["agents"]["4"])
            s = run.wait_for(lambda s: s["lost"] == [4] and s["leader"]["epoch"] >= 1, 20,
                             "UAV 4 lost, re-planned")
            self.assertTrue(s["surveillance"]["covered"])
            self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 120),
                            "the run did not finish")
        finally:
            run.down()
        with open(os.path.join(run.run_dir, "summary.json")) as f:
            summary = json.load(f)
        sv = summary["surveillance"]
        self.assertEqual(sv["spares"], 1)
        self.assertGreaterEqual(sv["coverage"], 0.99)
        self.assertLess(sv["longest_gap_s"], 1.0)
        replans = [e for e in events_of(run) if e["event"] == "replan"]
        self.assertTrue(replans and "covered: 6 >= N* = 6" in replans[0]["detail"], replans)
        # Once the six have moved (10 s after the re-plan), the target is always seen: in
        # every 50 Hz period some UAV's latest reading (held 0.25 s + 2.5 periods, as the
        # recorder's tally holds it for an agent descheduled a moment) sees it.
        settled = float(replans[0]["t"]) + 10.0
        hold = 0.25 + 2.5 * 0.02
        seen_at = sorted(float(row[0]) for row in read_rows(
            os.path.join(run.run_dir, "agents.csv"))[1:] if row[-1] == "1")
        unseen, k, t = [], 0, settled
        while t < summary["duration"] - 0.5:
            while k < len(seen_at) and seen_at[k] < t - hold:
                k += 1
            if not (k < len(seen_at) and seen_at[k] <= t):
                unseen.append(round(t, 2))
            t += 0.02
        self.assertEqual(unseen[:20], [], "unseen after the re-plan settled")


class FaultInjectionTest(unittest.TestCase):
    """The scenario's faults, carried out by `swarm up` in the foreground and scored: agent
    3 killed at 12 s and started again at 32 s, the leader stopped for 2 s at 55 s (20 s
    apart: five survivors re-spaced 8 m take about 10 s to be within 0.05 m, the restarted
    agent, 20 m from its slot, about 15 s). Each
    is detected (a loss within 2 s), the swarm is back within tolerance after each, the recording
    has every step of every agent process (nothing lost), and the score is in
    summary.json."""

    FAULTS = ("faults:\n"
              "  - {t: 12, kill: agent 3}\n"
              "  - {t: 32, restart: agent 3}\n"
              "  - {t: 55, stop: leader, for: 2}\n")

    def test_faults_are_carried_out_and_scored(self):
        scenario = shortened(self, "polygon30.yaml", "duration: 40", "duration: 78")
        with open(scenario, "a") as f:
            f.write(self.FAULTS)
        folder = tempfile.mkdtemp(prefix="swarm-test-")
        run_dir = os.path.join(folder, "run")
        env = dict(os.environ, SWARM_DOMAIN=str(domain_for(43)), SWARM_RUNS_DIR=folder)
        env.pop("CYCLONEDDS_URI", None)
        try:
            out = subprocess.run([SWARM, "up", "--scenario", scenario, "-n", "6", "--run-dir",
                                  run_dir, "--domain", str(domain_for(43)), "--clock",
                                  "realtime", "--rate", "20"], env=env, capture_output=True,
                                 text=True, timeout=240)
        finally:
            subprocess.run([SWARM, "down", "--run-dir", run_dir], env=env,
                           capture_output=True, timeout=60)
        text = out.stdout + out.stderr
        self.assertEqual(out.returncode, 0, text[-4000:])
        self.assertIn("fault at t = 12", text)
        self.assertIn("faults (tolerance", text)
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
        score = summary["faults"]
        self.assertEqual([f["fault"] for f in score["faults"]],
                         ["kill agent 3", "restart agent 3", "stop leader for 2 s"])
        for f in score["faults"]:
            self.assertIsNotNone(f["detect_s"], f)
            # A loss is seen in 0.5 s + 5 periods, a silent leader in 1 s; a restarted
            # process must first come up and discover the hubs.
            self.assertLess(f["detect_s"], 5.0 if f["fault"].startswith("restart") else 2.0, f)
            self.assertIsNotNone(f["recover_s"], f)
        self.assertTrue(score["recording_complete"], score)
        info = runs.read_run(run_dir)
        self.assertEqual([p for p in runs.recorded_pids(info) if procfs.alive(p)], [])


class LockstepLossTest(unittest.TestCase):
    """A lockstep run cannot go on without an agent (its ticks are swarm-sim's): killing
    one ends the run, `swarm up` exits non-zero and names it."""

    def test_killed_agent_ends_the_run_naming_it(self):
        scenario = os.path.join(CONFIG, "table1_hexagon.yaml")
        folder = tempfile.mkdtemp(prefix="swarm-test-")
        run_dir = os.path.join(folder, "run")
        env = dict(os.environ, SWARM_DOMAIN=str(domain_for(42)), SWARM_RUNS_DIR=folder)
        env.pop("CYCLONEDDS_URI", None)
        up = subprocess.Popen([SWARM, "up", "--scenario", scenario, "--run-dir", run_dir,
                               "--domain", str(domain_for(42)), "--clock", "lockstep"],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True)
        try:
            deadline = time.monotonic() + 60
            info = None
            while time.monotonic() < deadline:
                try:
                    info = runs.read_run(run_dir)
                except Exception:  # not written yet
                    info = None
                if info and info.get("state") == "running":
                    break
                time.sleep(0.2)
            self.assertEqual(info and info.get("state"), "running")
            # Let it run a little, then kill agent 4.
            time.sleep(2.0)
            kill(self, info["pids"]["agents"]["4"])
            out, _ = up.communicate(timeout=120)
        finally:
            if up.poll() is None:
                up.kill()
                up.communicate()
            subprocess.run([SWARM, "down", "--run-dir", run_dir], env=env,
                           capture_output=True, timeout=60)
        self.assertNotEqual(up.returncode, 0, out)
        self.assertIn("agent 4 is lost", out)
        self.assertIn("run FAILED", out)
        info = runs.read_run(run_dir)
        survivors = [p for p in runs.recorded_pids(info) if procfs.alive(p)]
        self.assertEqual(survivors, [])


if __name__ == "__main__":
    unittest.main()
