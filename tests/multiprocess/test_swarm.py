#!/usr/bin/python3
"""Multi-process tests of the distributed swarm (ctest label `multiprocess`).

Each test launches real processes through scripts/swarm on its own DDS domain, bounds
every wait, and brings the run down by PID (scripts/swarm down), checking that no
process of the run survives. Run one: test_swarm.py LockstepTest
"""
import csv
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

# The helpers the launcher and the benchmark use: <repo>/scripts/swarmtools.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)),
                                os.pardir, os.pardir, "scripts"))
from swarmtools import paths, procfs, runs  # noqa: E402
from swarmtools.procs import Proc  # noqa: E402
from swarmtools import status as coordinator_status  # noqa: E402
from swarmtools.domains import DOMAIN_MAX  # noqa: E402
# run.mcap read back with @mcap/core: <repo>/tests/mcap.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), os.pardir, "mcap"))
import mcap_check  # noqa: E402

REPO = str(paths.REPO)
BUILD = os.environ.get("SWARM_BUILD_DIR", os.path.join(REPO, "build"))
SWARM = str(paths.SWARM)
COORDINATOR = str(paths.bin_path("coordinator", BUILD))
SIM = str(paths.bin_path("sim", BUILD))
AGENT = str(paths.bin_path("agent", BUILD))
CONFIG = os.path.join(REPO, "config")


def domain_for(offset):
    # 10..99, the multi-process range of tests/support/test_domains.h (where every test
    # domain range is listed). Offsets in use: 1..9, 11..14 (FeatureLockstepTest), 20
    # (ViewTest), 21 (LeaderRestartTest), 23..24 (AssignmentLockstepTest), 25
    # (Lockstep3DTest's disturbed run), 30 (CoordinatorKillTest), 31
    # (CoordinatorRestartTest); test_membership.py uses 40..49.
    return 10 + (os.getpid() * 7 + offset) % 90


class Run:
    """A detached swarm run with its own domain and folder."""

    def __init__(self, test, scenario, extra, domain):
        self.test = test
        self.domain = domain
        self.dir = tempfile.mkdtemp(prefix="swarm-test-")
        self.run_dir = os.path.join(self.dir, "run")
        self.env = dict(os.environ, SWARM_DOMAIN=str(domain), SWARM_RUNS_DIR=self.dir)
        if "--discovery" in extra:   # the CLI must use the run's discovery mode
            self.env["SWARM_DISCOVERY"] = extra[extra.index("--discovery") + 1]
        self.env.pop("CYCLONEDDS_URI", None)  # each process generates its own config
        cmd = [SWARM, "up", "--scenario", scenario, "--run-dir", self.run_dir,
               "--domain", str(domain), "--detach"] + extra
        out = subprocess.run(cmd, env=self.env, capture_output=True, text=True, timeout=60)
        test.assertEqual(out.returncode, 0, out.stderr)
        self.info = runs.read_run(self.run_dir)

    def pids(self):
        return runs.recorded_pids(self.info)

    def cli(self, *args, timeout=20):
        return subprocess.run([COORDINATOR] + list(args), env=self.env, capture_output=True,
                              text=True, timeout=timeout)

    def status(self):
        return coordinator_status.query(COORDINATOR, self.env, timeout=5)

    def wait_for(self, predicate, timeout, what):
        found, last = coordinator_status.wait_for(COORDINATOR, self.env, predicate, timeout,
                                                  poll_s=0.2, query_timeout=5)
        if found is not None:
            return found
        self.test.fail("timed out after %.0f s waiting for %s; last status: %s"
                       % (timeout, what, json.dumps(last)[:2000]))

    def wait_exit(self, pid, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not procfs.alive(pid):
                return True
            time.sleep(0.1)
        return False

    def down(self):
        out = subprocess.run([SWARM, "down", "--run-dir", self.run_dir], env=self.env,
                             capture_output=True, text=True, timeout=120)
        # A process that has been told to go may still be tearing down its memory (its
        # cmdline is already empty, so `swarm down` counts it gone; ASan processes take
        # seconds): only one still there after a bounded wait survived.
        deadline = time.monotonic() + 15
        survivors = [p for p in self.pids() if procfs.alive(p)]
        while survivors and time.monotonic() < deadline:
            time.sleep(0.2)
            survivors = [p for p in survivors if procfs.alive(p)]
        self.test.assertEqual(survivors, [], "processes survived swarm down: %s" % survivors)
        self.test.assertEqual(out.returncode, 0, out.stdout + out.stderr)


def read_rows(path):
    with open(path) as f:
        return list(csv.reader(f))


class LockstepTest(unittest.TestCase):
    """The Table III/IV run with 6 agent processes, reshapes sent from the CLI at the
    scenario's ticks, equals swarm-sim's run of the same scenario within 1e-9."""

    def test_transformation_equals_simulation(self):
        scenario = os.path.join(CONFIG, "table3_transformation.yaml")
        run = Run(self, scenario, ["--clock", "lockstep", "--manual-reshapes"], domain_for(1))
        try:
            # The leader holds at each scheduled reshape tick until the CLI names it.
            for tick, formation in ((20000, "line"), (50000, "triangle")):
                run.wait_for(lambda s: s["leader"] and s["leader"]["tick"] == tick - 1,
                             300, "the leader to hold before tick %d" % tick)
                out = run.cli("reshape", formation, "--at-tick", str(tick), "--timeout", "10")
                self.assertEqual(out.returncode, 0, out.stderr)
            self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 300),
                            "the run did not finish")
        finally:
            run.down()
        sim_dir = os.path.join(run.dir, "sim")
        subprocess.run([SIM, scenario, "--out", sim_dir, "--no-plots", "-q"], check=True,
                       timeout=120)
        for name in ("agents.csv", "leaders.csv"):
            dds_rows = read_rows(os.path.join(run.run_dir, name))
            sim_rows = read_rows(os.path.join(sim_dir, name))
            self.assertEqual(len(dds_rows), len(sim_rows), name)
            self.assertEqual(dds_rows[0], sim_rows[0])
            worst = 0.0
            for a, b in zip(dds_rows[1:], sim_rows[1:]):
                for x, y in zip(a, b):
                    try:
                        worst = max(worst, abs(float(x) - float(y)))
                    except ValueError:
                        self.assertEqual(x, y)  # the mode column
            self.assertLessEqual(worst, 1e-9, name)
        with open(os.path.join(run.run_dir, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual([c["formation"] for c in summary["formation_changes"]],
                         ["hexagon", "line", "triangle"])
        # The recorder's run.mcap holds the samples it wrote to agents.csv, decoded by a
        # reader swarmform did not write, and the Foxglove scene of the 6 agents.
        mcap_check.check_run_mcap(self, run.run_dir, 6)


def compare_recordings(test, run_dir, sim_dir):
    """agents.csv and leaders.csv of the process run equal swarm-sim's byte for byte."""
    for name in ("agents.csv", "leaders.csv"):
        with open(os.path.join(run_dir, name), "rb") as f:
            dds = f.read()
        with open(os.path.join(sim_dir, name), "rb") as f:
            sim = f.read()
        test.assertGreater(len(sim), 0, name)
        if dds != sim:
            dds_rows = dds.decode().splitlines()
            sim_rows = sim.decode().splitlines()
            first = next((i for i, (a, b) in enumerate(zip(dds_rows, sim_rows)) if a != b),
                         min(len(dds_rows), len(sim_rows)))
            test.fail("%s differs from swarm-sim's from line %d (%d vs %d lines):\n"
                      "  processes: %s\n  swarm-sim: %s"
                      % (name, first + 1, len(dds_rows), len(sim_rows),
                         dds_rows[first] if first < len(dds_rows) else "<end>",
                         sim_rows[first] if first < len(sim_rows) else "<end>"))



def run_to_end(test, scenario, args, domain, timeout):
    """Starts the run, waits (up to `timeout` s) for its coordinator to finish, stops
    whatever is left, and returns the Run."""
    run = Run(test, scenario, args, domain)
    try:
        test.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], timeout),
                        "the run did not finish")
    finally:
        run.down()
    return run


def equals_simulation(test, run, scenario):
    """Runs swarm-sim on the scenario and checks the process run's recording equals it."""
    sim_dir = os.path.join(run.dir, "sim")
    subprocess.run([SIM, scenario, "--out", sim_dir, "--no-plots", "-q"], check=True,
                   timeout=60)
    compare_recordings(test, run.run_dir, sim_dir)


def shortened(test, name, old, new):
    """A copy of config/NAME with `old` (which must occur) replaced by `new`, in a folder
    removed when the test ends."""
    with open(os.path.join(CONFIG, name)) as f:
        text = f.read()
    test.assertIn(old, text)
    folder = tempfile.mkdtemp(prefix="swarm-test-")
    test.addCleanup(shutil.rmtree, folder, True)
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write(text.replace(old, new))
    return path

class Lockstep3DTest(unittest.TestCase):
    """3D agents as processes: the climbing octahedron (6 agents, 15 s at dt = 0.01 s, a
    scheduled reshape to two_ring at 8 s) run by scripts/swarm in lockstep (agents get
    --model 3d) records the same agents.csv/leaders.csv as swarm-sim, byte for byte, and so
    does the disturbed two-ring with the robust term; an agent started with the wrong
    --model refuses to run."""

    SCENARIO = os.path.join(CONFIG, "climbing_octahedron_short.yaml")

    def test_climbing_octahedron_equals_simulation(self):
        run = run_to_end(self, self.SCENARIO, ["--clock", "lockstep"], domain_for(5), 90)
        with open(os.path.join(run.run_dir, "agent-1.log")) as f:
            log = f.read()
        self.assertIn("0 bad slots", log)
        equals_simulation(self, run, self.SCENARIO)
        with open(os.path.join(run.run_dir, "agents.csv")) as f:
            self.assertEqual(f.readline().strip(),
                             "t,agent,x,y,z,theta,phi,v,omega,tau,u,ex,ey,ez,pos_err,mode")
        with open(os.path.join(run.run_dir, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(summary["model"], "3d")
        self.assertEqual([c["formation"] for c in summary["formation_changes"]],
                         ["octahedron", "two_ring"])
        for png in ("trajectories.png", "side.png", "errors.png"):
            self.assertTrue(os.path.isfile(os.path.join(run.run_dir, png)), png)
        with open(os.path.join(run.run_dir, "status.txt")) as f:
            self.assertIn("|E_xy| [m]", f.read())

    def test_disturbed_robust_two_ring_equals_simulation(self):
        """The disturbed climbing two-ring with the 3D robust term (math.md 5.3), 10 s at
        dt = 0.01 s, 8 agent processes: each process draws its own [delta_omega,
        delta_tau, delta_u] and adds the term, and the recording equals swarm-sim's."""
        scenario = shortened(self, "climbing_two_ring_robust.yaml", "duration: 60",
                             "duration: 10")
        run = run_to_end(self, scenario, ["--clock", "lockstep"], domain_for(25), 90)
        equals_simulation(self, run, scenario)

    def test_wrong_model_is_refused(self):
        env = dict(os.environ, SWARM_DOMAIN=str(domain_for(6)))
        out = subprocess.run([AGENT, "--scenario", self.SCENARIO, "--id", "1", "--model", "2d"],
                             env=env, capture_output=True, text=True, timeout=30)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("--model 2d: the scenario", out.stderr)
        self.assertIn("is model 3d", out.stderr)
        out = subprocess.run([AGENT, "--scenario", self.SCENARIO, "--id", "1", "--model", "4d"],
                             env=env, capture_output=True, text=True, timeout=30)
        self.assertNotEqual(out.returncode, 0)


class AssignmentLockstepTest(unittest.TestCase):
    """Slot assignment by least travel (issue #12) as processes: the climbing octahedron's
    reshape to two_ring with `assignment: min_travel`, carried out by the coordinator on
    its schedule, and the same reshape sent from the CLI with `--assign min_travel` over
    the scenario's fixed rule, each record what swarm-sim records for `assignment:
    min_travel`, byte for byte. (With the fixed rule agent 6, below VL1, would take a slot
    of the upper ring.)"""

    SCENARIO = "climbing_octahedron_short.yaml"

    def min_travel_scenario(self):
        return shortened(self, self.SCENARIO, "formation: octahedron\n",
                         "formation: octahedron\nassignment: min_travel\n")

    def check_assigned(self, run):
        with open(os.path.join(run.run_dir, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual([c["formation"] for c in summary["formation_changes"]],
                         ["octahedron", "two_ring"])
        rings = {s["id"]: s for s in summary["formation_changes"][1]["slots"]}
        self.assertGreater(rings[5]["z"], 0)  # the top vertex to the upper ring
        self.assertLess(rings[6]["z"], 0)  # the bottom one to the lower

    def test_scheduled_reshape_equals_simulation(self):
        scenario = self.min_travel_scenario()
        run = run_to_end(self, scenario, ["--clock", "lockstep"], domain_for(23), 90)
        equals_simulation(self, run, scenario)
        self.check_assigned(run)

    def test_cli_assign_overrides_the_scenario(self):
        scenario = os.path.join(CONFIG, self.SCENARIO)  # assignment: fixed (the default)
        run = Run(self, scenario, ["--clock", "lockstep", "--manual-reshapes"], domain_for(24))
        try:
            run.wait_for(lambda s: s["leader"] and s["leader"]["tick"] == 799, 90,
                         "the leader to hold before tick 800")
            out = run.cli("reshape", "two_ring", "--assign", "min-travel")
            self.assertEqual(out.returncode, 2, out.stderr)  # a usage error, nothing sent
            self.assertIn("did you mean 'min_travel'?", out.stderr)
            out = run.cli("reshape", "two_ring", "--assign", "min_travel", "--at-tick", "800",
                          "--timeout", "10")
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 90),
                            "the run did not finish")
        finally:
            run.down()
        equals_simulation(self, run, self.min_travel_scenario())
        self.check_assigned(run)


class SurveillanceTest(unittest.TestCase):
    """Chapter IV as processes: swarm-target publishes the ground target, the leader puts
    VL1 on it, scripts/swarm spawns the planner's N* agents, the recorder measures
    coverage. Lockstep equals swarm-sim byte for byte; realtime keeps the target seen."""

    def load_summary(self, run):
        with open(os.path.join(run.run_dir, "summary.json")) as f:
            return json.load(f)["surveillance"]

    def test_fig17_lockstep_equals_simulation_and_covers(self):
        scenario = os.path.join(CONFIG, "surveillance_fig17.yaml")
        run = Run(self, scenario, ["--clock", "lockstep"], domain_for(7))
        try:
            self.assertEqual(len(run.info["pids"]["agents"]), 3)  # N_II* = ceil(2.99889)
            self.assertTrue(run.info["pids"].get("target"), "no target process")
            self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 120),
                            "the run did not finish")
        finally:
            run.down()
        equals_simulation(self, run, scenario)
        sv = self.load_summary(run)
        self.assertEqual(sv["case"], "II")
        self.assertEqual(sv["coverage"], 1.0)
        self.assertEqual(sv["speed_breach_ticks"], 0)
        self.assertTrue(os.path.isfile(os.path.join(run.run_dir, "surveillance.png")))
        with open(os.path.join(run.run_dir, "target.log")) as f:
            self.assertIn("0 bad leader samples", f.read())

    def test_fig16_naive_count_leaves_gaps(self):
        scenario = os.path.join(CONFIG, "surveillance_fig16_naive.yaml")
        run = run_to_end(self, scenario, ["--clock", "lockstep"], domain_for(8), 120)
        sv = self.load_summary(run)
        self.assertEqual(sv["agents"], 4)
        self.assertLess(sv["coverage"], 0.9)
        self.assertGreater(sv["longest_gap_s"], 0.5)

    def test_fig16_realtime_keeps_the_target_seen(self):
        # Fig. 16 shortened to 20 s, on the wall clock at 50 Hz.
        scenario = shortened(self, "surveillance_fig16.yaml", "duration: 60", "duration: 20")
        run = Run(self, scenario, ["--clock", "realtime", "--rate", "50"], domain_for(9))
        try:
            self.assertEqual(len(run.info["pids"]["agents"]), 6)  # N_I* = 6
            run.wait_for(lambda s: s["leader"] is not None, 60, "the leader")
            out = run.cli("guide", "--speed", "1", "--omega", "0", "--timeout", "10")
            self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
            self.assertIn("the target drives the formation", out.stderr)
            self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 120),
                            "the run did not finish")
        finally:
            run.down()
        sv = self.load_summary(run)
        self.assertGreaterEqual(sv["coverage"], 0.98)
        self.assertEqual(sv["speed_breach_ticks"], 0)
        # The run begins where swarm-sim's does, however long the processes took to come
        # up: each agent's first row is its initial state at t = 0 (agents hold it until
        # the leader's first sample; UAVs used to fly on at v_min meanwhile).
        sim_dir = os.path.join(run.dir, "sim")
        subprocess.run([SIM, scenario, "--out", sim_dir, "--no-plots", "-q"], check=True,
                       timeout=60)
        def first_rows(path):
            first = {}
            for row in read_rows(path)[1:]:
                first.setdefault(int(row[1]), [float(v) for v in row[:1] + row[2:6]])
            return first  # agent: [t, x, y, theta, v]
        processes = first_rows(os.path.join(run.run_dir, "agents.csv"))
        simulated = first_rows(os.path.join(sim_dir, "agents.csv"))
        self.assertEqual(sorted(processes), sorted(simulated))
        for agent, row in simulated.items():
            for got, want in zip(processes[agent], row):
                self.assertAlmostEqual(got, want, delta=1e-9,
                                       msg="agent %d's first row: %s, not %s"
                                       % (agent, processes[agent], row))
        # Issue #13: as accurate as lockstep, within 2x at the end (measured 0.78x: the
        # UAVs at their speed limits about the weaving target end 0.14 vs 0.18 m off).
        def end_error(folder):
            with open(os.path.join(folder, "summary.json")) as f:
                return json.load(f)["segments"][-1]["worst_end_pos_err"]
        self.assertLessEqual(end_error(run.run_dir), 2.0 * end_error(sim_dir))


class FeatureLockstepTest(unittest.TestCase):
    """Issue #4's features as processes, each scenario shortened: the disturbed run with
    the Lyapunov-redesign term (each agent process draws its own seeded disturbance and
    adds the robust term), the standstill (polar) controller from rest, input limits, and
    the Fig. 8/9 guidance. Each recording equals swarm-sim's byte for byte."""

    CASES = (("table1_robust.yaml", "duration: 60", "duration: 8"),
             ("stationary_hexagon.yaml", "duration: 120", "duration: 15"),
             ("table1_hexagon_limited.yaml", "duration: 60", "duration: 6"),
             ("fig9_rotation.yaml", "duration: 60", "duration: 6"))

    def test_feature_runs_equal_simulation(self):
        for k, (name, old, new) in enumerate(self.CASES):
            with self.subTest(scenario=name):
                scenario = shortened(self, name, old, new)
                run = run_to_end(self, scenario, ["--clock", "lockstep"], domain_for(11 + k), 120)
                equals_simulation(self, run, scenario)


class RealtimeTest(unittest.TestCase):
    """100 agent processes in a 100-gon at 20 Hz on the 2-core machine (star discovery)
    converge below 0.05 m; status lists 100 alive; swarm down leaves nothing behind."""

    def test_hundred_agents_converge(self):
        run = Run(self, os.path.join(CONFIG, "polygon30.yaml"),
                  ["-n", "100", "--clock", "realtime", "--rate", "20"], domain_for(2))
        try:
            status = run.wait_for(
                lambda s: s["alive"] == 100 and all(
                    a.get("pos_err", 1e9) < 0.05 for a in s["agents"]),
                180, "100 agents alive below 0.05 m")
            self.assertEqual(status["alive"], 100)
            self.assertEqual(len(status["agents"]), 100)
            table = run.cli("status")
            self.assertEqual(table.returncode, 0, table.stderr)
            self.assertIn("agents alive: 100 of 100", table.stdout)
        finally:
            run.down()


class DiscoveryTest(unittest.TestCase):
    """Star discovery as the processes see it: every agent reports (AgentState.participants,
    counted from DDS's own DCPSParticipant cache) exactly the leader and the coordinator;
    two runs at once on two domains never see each other; mesh shows the contrast; a
    domain whose fixed ports would collide is refused before anything starts."""

    def assert_star(self, run, n):
        status = run.wait_for(
            lambda s: s["alive"] == n and all(a.get("participants") == 2 for a in s["agents"]),
            120, "%d agents alive, each having discovered exactly 2 participants" % n)
        self.assertEqual(status["agent_count"], n)
        self.assertEqual(status["bad_samples"], 0, "samples from another run arrived")
        # Held, not a passing moment: a second look a few seconds later.
        time.sleep(3)
        status = run.status()
        self.assertIsNotNone(status)
        self.assertEqual(sorted({a.get("participants") for a in status["agents"]}), [2])
        self.assertEqual(status["bad_samples"], 0)

    def test_two_star_runs_agents_discover_only_their_hubs(self):
        big = Run(self, os.path.join(CONFIG, "polygon30.yaml"),
                  ["--clock", "realtime", "--rate", "20", "--discovery", "star"], domain_for(7))
        try:
            small = Run(self, os.path.join(CONFIG, "polygon30.yaml"),
                        ["-n", "7", "--clock", "realtime", "--rate", "20"], domain_for(8))
            try:
                self.assertEqual(small.info["discovery"], "star")   # the default
                self.assert_star(big, 30)
                self.assert_star(small, 7)
                for run in (big, small):
                    with open(os.path.join(run.run_dir, "dds", "agent.xml")) as f:
                        xml = f.read()
                    self.assertEqual(xml.count("<Peer "), 2, xml)
            finally:
                small.down()
        finally:
            big.down()

    def test_mesh_agents_discover_everyone(self):
        run = Run(self, os.path.join(CONFIG, "polygon30.yaml"),
                  ["-n", "8", "--clock", "realtime", "--rate", "20", "--discovery", "mesh"],
                  domain_for(9))
        try:
            # 7 other agents + leader + coordinator (+ the status CLI itself while it asks)
            status = run.wait_for(
                lambda s: s["alive"] == 8 and all(a.get("participants", 0) >= 9
                                                  for a in s["agents"]),
                60, "8 mesh agents each having discovered all 9 other processes")
            self.assertEqual(status["alive"], 8)
        finally:
            run.down()

    def test_colliding_domain_is_refused(self):
        folder = tempfile.mkdtemp(prefix="swarm-test-")
        self.addCleanup(shutil.rmtree, folder, True)
        env = dict(os.environ, SWARM_RUNS_DIR=folder)
        # A domain whose fixed ports (7400 + 250 d + 0..15) lie inside this host's ephemeral
        # port range, where another process's socket may hold them.
        first, last = procfs.ephemeral_port_range()
        domain = -(-(first - 7400) // 250)      # ceil: the first domain above `first`
        self.assertLessEqual(7400 + 250 * domain + 15, last, "ephemeral range too narrow")
        self.assertLessEqual(domain, DOMAIN_MAX)
        out = subprocess.run([SWARM, "up", "--scenario", os.path.join(CONFIG, "polygon30.yaml"),
                              "--domain", str(domain), "--discovery", "star", "--detach",
                              "--run-dir", os.path.join(folder, "run")],
                             env=env, capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 2, out.stdout + out.stderr)
        self.assertIn("domain %d" % domain, out.stderr)
        self.assertIn("ephemeral port range", out.stderr)
        self.assertIn("star domains usable here: 0..", out.stderr)
        self.assertFalse(os.path.exists(os.path.join(folder, "run", "run.json")),
                         "a refused domain must start nothing")
        # The processes refuse it themselves too (one clear line, exit 1, nothing crashes).
        agent = subprocess.run([AGENT, "--scenario",
                                os.path.join(CONFIG, "polygon30.yaml"), "--id", "1",
                                "--domain", str(domain), "--discovery", "star"],
                               capture_output=True, text=True, timeout=30)
        self.assertEqual(agent.returncode, 1, agent.stderr)
        self.assertIn("ephemeral port range", agent.stderr)
        # Mesh binds fixed multicast ports (7400 + 250 d, + 1): refused there too ...
        cfg = subprocess.run([COORDINATOR, "dds-config", "agent", "--domain", str(domain),
                              "--discovery", "mesh"], capture_output=True, text=True, timeout=30)
        self.assertEqual(cfg.returncode, 2, cfg.stdout + cfg.stderr)
        self.assertIn("mesh discovery binds fixed ports", cfg.stderr)
        # ... and a good domain gives a config.
        cfg = subprocess.run([COORDINATOR, "dds-config", "agent", "--domain", "42",
                              "--discovery", "mesh"], capture_output=True, text=True, timeout=30)
        self.assertEqual(cfg.returncode, 0, cfg.stderr)
        self.assertIn("<AllowMulticast>true</AllowMulticast>", cfg.stdout)


class CliErrorTest(unittest.TestCase):
    """Bad commands are explained, exit non-zero, and leave the running swarm as it was."""

    def test_errors_leave_the_swarm_unaffected(self):
        run = Run(self, os.path.join(CONFIG, "table1_hexagon.yaml"),
                  ["--clock", "realtime", "--rate", "20"], domain_for(3))
        try:
            before = run.wait_for(lambda s: s["alive"] == 6 and s["leader"], 60, "6 agents")
            epoch = before["leader"]["epoch"]

            # Usage errors exit 2 at once, naming what is near.
            out = run.cli("reshape", "pentagram")
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn("unknown formation 'pentagram'", out.stderr)
            out = run.cli("reshap", "line")
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn("did you mean 'reshape'?", out.stderr)
            # Without SWARM_DOMAIN the CLI finds the run from its record.
            env = dict(run.env)
            env.pop("SWARM_DOMAIN")
            out = subprocess.run([COORDINATOR, "status", "--json"], env=env,
                                 capture_output=True, text=True, timeout=30)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertEqual(json.loads(out.stdout)["agent_count"], 6)

            bad = os.path.join(run.dir, "bad.yaml")
            with open(bad, "w") as f:
                f.write("name: broken\nslots:\n  - {d: 10, alpha: 0}\n  - {d: -1, alpha: 1}\n")
            out = run.cli("reshape", bad)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("slots[1].d = -1: must be > 0", out.stderr)

            wrong_count = os.path.join(run.dir, "three.yaml")
            with open(wrong_count, "w") as f:
                f.write("name: three\nslots:\n  - {d: 10, alpha: 0}\n  - {d: 10, alpha: 2}\n"
                        "  - {d: 10, alpha: 4}\n")
            out = run.cli("reshape", wrong_count)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("3 slots for 6 agents", out.stderr)

            out = run.cli("reshape", "/nonexistent/formation.yaml")
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("no such file", out.stderr)

            after = run.wait_for(lambda s: s["alive"] == 6, 10, "6 agents still alive")
            self.assertEqual(after["leader"]["epoch"], epoch, "a refused reshape changed the epoch")

            # A good command still works afterwards.
            out = run.cli("reshape", "line")
            self.assertEqual(out.returncode, 0, out.stderr)
            run.wait_for(lambda s: s["leader"]["epoch"] == epoch + 1, 10, "the new epoch")
            out = run.cli("guide", "--speed", "nan", "--omega", "0")
            self.assertEqual(out.returncode, 2, out.stderr)
            out = run.cli("guide", "--speed", "2", "--omega", "0.1")
            self.assertEqual(out.returncode, 0, out.stderr)

            # stop ends the run: every process exits by itself and the recording is written.
            out = run.cli("stop", "--timeout", "15")
            self.assertEqual(out.returncode, 0, out.stderr)
            for pid in run.pids():
                self.assertTrue(run.wait_exit(pid, 20), "pid %d still running after stop" % pid)
            with open(os.path.join(run.run_dir, "summary.json")) as f:
                summary = json.load(f)
            self.assertEqual([c["formation"] for c in summary["formation_changes"]],
                             ["hexagon", "line"])
            # The launcher is gone (detached): status reads the processes, not run.json.
            out = subprocess.run([SWARM, "status"], env=run.env, capture_output=True,
                                 text=True, timeout=60)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("no swarm running in", out.stdout)
            self.assertNotIn("state running", out.stdout + out.stderr)
        finally:
            run.down()

    def test_no_coordinator(self):
        env = dict(os.environ, SWARM_DOMAIN=str(domain_for(4)))
        start = time.monotonic()
        out = subprocess.run([COORDINATOR, "status", "--timeout", "1"], env=env,
                             capture_output=True, text=True, timeout=30)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("no coordinator answered", out.stderr)
        self.assertLess(time.monotonic() - start, 20)
        # No domain named and no run recorded: said at once, exit 2.
        env.pop("SWARM_DOMAIN")
        env["SWARM_RUNS_DIR"] = tempfile.mkdtemp(prefix="swarm-test-runs-")
        start = time.monotonic()
        out = subprocess.run([COORDINATOR, "stop"], env=env, capture_output=True, text=True,
                             timeout=30)
        self.assertEqual(out.returncode, 2, out.stderr)
        self.assertIn("no swarm running in " + env["SWARM_RUNS_DIR"], out.stderr)
        # At once: not the 5 s a CLI waits for an answer (generous for a loaded machine).
        self.assertLess(time.monotonic() - start, 4.0)
        os.rmdir(env["SWARM_RUNS_DIR"])


class ViewTest(unittest.TestCase):
    """The live view in headless Chromium (tests/multiprocess/cdp.py): a lockstep run of 6
    agent processes with --view and the CLI's reshapes, so the leader holds before each
    reshape tick and the page's frame stands still at a known tick. At both holds the page
    shows the 6 agents at agents.csv's positions of that tick (to 1e-6) and the formation
    in force; at the end it has the last tick and was told the run ended; the replay of
    the run folder (`swarm-coordinator view`) plays and pauses at agents.csv's positions;
    the console logged no error; the recording still equals swarm-sim's byte for byte."""

    EDITS = (("dt: 0.001", "dt: 0.01"), ("duration: 80", "duration: 3"),
             ("record_every: 20", "record_every: 1"), ("{t: 20, formation: line}", "{t: 1, formation: line}"),
             ("{t: 50, formation: triangle}", "{t: 2, formation: triangle}"))

    def scenario(self):
        with open(os.path.join(CONFIG, "table3_transformation.yaml")) as f:
            text = f.read()
        for old, new in self.EDITS:
            self.assertEqual(text.count(old), 1, old)
            text = text.replace(old, new)
        folder = tempfile.mkdtemp(prefix="swarm-test-")
        self.addCleanup(shutil.rmtree, folder, True)
        path = os.path.join(folder, "view_transformation.yaml")
        with open(path, "w") as f:
            f.write(text)
        return path

    def wait_page(self, browser, predicate, timeout, what):
        deadline = time.monotonic() + timeout
        state = None
        while time.monotonic() < deadline:
            state = browser.evaluate("window.swarmView ? window.swarmView.state() : null")
            if state and predicate(state):
                return state
            time.sleep(0.1)
        self.fail("timed out after %.0f s waiting for the page to show %s; it shows %s"
                  % (timeout, what, json.dumps(state)[:1000]))

    def replay(self, browser, run_dir):
        """`swarm-coordinator view RUN_DIR` in the browser: it plays, and pauses on the
        button; returns the paused page's state."""
        view = subprocess.Popen([COORDINATOR, "view", run_dir, "--port", "0"],
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True)
        try:
            line = view.stdout.readline().strip()
            self.assertRegex(line, r"^view: http://127\.0\.0\.1:\d+/$")
            browser.navigate(line.split(" ", 1)[1])
            self.wait_page(browser, lambda s: s.get("mode") == "replay" and s.get("frames", 0) >= 3,
                           20, "the replay playing")
            browser.evaluate("document.getElementById('play').click()")
            # A frame requested before the click may still land: paused means two looks
            # half a second apart agree (within 10 s on a loaded machine).
            paused = browser.evaluate("window.swarmView.state()")
            deadline = time.monotonic() + 10
            while True:
                time.sleep(0.5)
                again = browser.evaluate("window.swarmView.state()")
                if again["tick"] == paused["tick"] or time.monotonic() > deadline:
                    break
                paused = again
            self.assertEqual(again["tick"], paused["tick"], "the replay went on after pause")
            self.assertEqual(len(paused["agents"]), 6)
            return paused
        finally:
            view.stdout.close()
            view.terminate()   # by its PID
            try:
                self.assertEqual(view.wait(10), 0)
            except subprocess.TimeoutExpired:
                view.kill()
                view.wait(10)
                self.fail("swarm-coordinator view did not stop on SIGTERM")

    def test_page_shows_the_recorded_positions(self):
        import cdp   # noqa: E402 (beside this file)
        scenario = self.scenario()
        start = time.monotonic()
        run = Run(self, scenario, ["--clock", "lockstep", "--manual-reshapes", "--view"],
                  domain_for(20))
        held = []
        try:
            url = run.info.get("view")
            self.assertRegex(url or "", r"^http://127\.0\.0\.1:\d+/$")
            with cdp.Browser() as browser:
                browser.navigate(url)
                for tick, formation, following in ((100, "hexagon", "line"),
                                                   (200, "line", "triangle")):
                    state = self.wait_page(browser, lambda s: s.get("tick") == tick - 1, 20,
                                           "the hold at tick %d" % (tick - 1))
                    self.assertEqual(state["mode"], "live")
                    self.assertEqual(state["formation"], formation)
                    held.append(state)
                    out = run.cli("reshape", following, "--at-tick", str(tick), "--timeout", "10")
                    self.assertEqual(out.returncode, 0, out.stderr)
                last = self.wait_page(browser, lambda s: s.get("ended"), 20, "the end of the run")
                self.assertEqual(last["tick"], 300)
                self.assertEqual(last["formation"], "triangle")
                self.assertEqual(browser.errors(), [])
                self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 30),
                                "the run did not finish")
                replayed = self.replay(browser, run.run_dir)
                self.assertEqual(browser.errors(), [])
        finally:
            run.down()
        rows = read_rows(os.path.join(run.run_dir, "agents.csv"))
        header = rows[0]
        col = {name: header.index(name) for name in ("t", "agent", "x", "y", "theta")}
        for state in held + [last, replayed]:
            at_t = {int(r[col["agent"]]): r for r in rows[1:]
                    if abs(float(r[col["t"]]) - state["t"]) < 1e-9}
            self.assertEqual(sorted(at_t), [1, 2, 3, 4, 5, 6], "agents.csv at t = %r" % state["t"])
            self.assertEqual([a["id"] for a in state["agents"]], [1, 2, 3, 4, 5, 6])
            for a in state["agents"]:
                row = at_t[a["id"]]
                self.assertTrue(a["alive"] or state is last, a)
                for key in ("x", "y", "theta"):
                    self.assertAlmostEqual(a[key], float(row[col[key]]), delta=1e-6,
                                           msg="agent %d %s at t = %r" % (a["id"], key, state["t"]))
        equals_simulation(self, run, scenario)


class CoordinatorKillTest(unittest.TestCase):
    """A realtime run (the Table I hexagon, 6 agents, 20 Hz, 14 s) whose coordinator is
    killed with SIGKILL after about 6 s: the agents fly on, and the recording written so
    far stays readable. agents.csv and leaders.csv: every line whole and parseable, rows
    in time order (an agent's always; across agents but for the late samples the
    coordinator logged), every agent there, the last row at most the reorder window plus
    a second older than the kill. run.mcap, without its footer, reads with @mcap/core's
    stream reader, its agent rows agents.csv's as flushed."""

    WINDOW_S = 0.75     # DdsRecorder::ReorderWindowS at 20 Hz
    RATE_HZ = 20.0
    KILL_AT_S = 6.0

    def read_csv(self, path, header_fields):
        """The rows of `path`; every line whole (ends in a newline) and with the header's
        field count."""
        with open(path, newline="") as f:
            text = f.read()
        self.assertTrue(text.endswith("\n"), "%s ends in the middle of a row" % path)
        lines = text.split("\n")[:-1]
        header = lines[0].split(",")
        self.assertEqual(len(header), header_fields, path)
        rows = []
        for n, line in enumerate(lines[1:], start=2):
            fields = line.split(",")
            self.assertEqual(len(fields), len(header), "%s:%d: %r" % (path, n, line))
            row = dict(zip(header, fields))
            for name, value in row.items():
                if name != "mode":
                    self.assertTrue(math.isfinite(float(value)), "%s:%d: %s" % (path, n, name))
            rows.append(row)
        return rows

    def test_a_killed_coordinator_leaves_a_readable_recording(self):
        scenario = shortened(self, "table1_hexagon.yaml", "duration: 60", "duration: 14")
        run = Run(self, scenario, ["--clock", "realtime", "--rate", "%g" % self.RATE_HZ],
                  domain_for(30))
        coordinator = next(r for r in runs.recorded(run.info) if r.role == "coordinator")
        try:
            status = run.wait_for(lambda s: s["alive"] == 6 and s["leader"] is not None
                                  and s["leader"]["t"] >= self.KILL_AT_S, 60,
                                  "6 agents and the leader past %g s" % self.KILL_AT_S)
            self.assertTrue(runs.is_ours(coordinator.pid, coordinator.start, coordinator.binary),
                            "the coordinator is not the process started")
            os.kill(coordinator.pid, signal.SIGKILL)
            # The run time at the kill: the leader saves each tick's state as the tick
            # before goes out (RUN/leader.checkpoint), so its t is the run's now. (The
            # status answer's t, plus the time since, counted the CLI's exit too.)
            with open(os.path.join(run.run_dir, "leader.checkpoint")) as f:
                kill_t = json.load(f)["t"]
            self.assertGreaterEqual(kill_t, status["leader"]["t"])
            self.assertTrue(run.wait_exit(coordinator.pid, 10), "the coordinator survived SIGKILL")
            files = {}
            for name in ("agents.csv", "leaders.csv", "run.mcap"):
                with open(os.path.join(run.run_dir, name), "rb") as f:
                    files[name] = f.read()
            # The agents fly on without the coordinator.
            leader = next(r for r in runs.recorded(run.info) if r.role == "leader")
            self.assertTrue(runs.is_ours(leader.pid, leader.start, leader.binary))
            # The CLI tells a dead coordinator from a busy one (exit 3 either way).
            out = run.cli("status", "--timeout", "3")
            self.assertEqual(out.returncode, 3, out.stdout + out.stderr)
            # (A client that starts after the kill finds no coordinator at all; one whose
            # discovery still holds the dead one's writers sees their liveliness lapsed.)
            self.assertTrue("the coordinator is not alive" in out.stderr
                            or "no coordinator answered" in out.stderr, out.stderr)
            self.assertNotIn("busy", out.stderr)
        finally:
            run.down()
        self.assertFalse(os.path.exists(os.path.join(run.run_dir, "summary.json")))
        for name, data in files.items():   # nobody wrote them after the kill
            with open(os.path.join(run.run_dir, name), "rb") as f:
                self.assertEqual(f.read(), data, name)

        agents = self.read_csv(os.path.join(run.run_dir, "agents.csv"), 12)
        leaders = self.read_csv(os.path.join(run.run_dir, "leaders.csv"), 8)
        self.assertTrue(leaders and agents, "the recording is empty")
        with open(os.path.join(run.run_dir, "coordinator.log")) as f:
            log = f.read()
        late = {(int(a), float(t)) for a, t in
                re.findall(r"late agent sample: agent (\d+) t=(\S+?),", log)}
        self.assertLessEqual(len(late), 50, "more late samples than the log lists one by one")
        newest = -1.0
        last = {}
        for n, row in enumerate(agents, start=2):
            t, agent = float(row["t"]), int(row["agent"])
            if t < newest:
                self.assertIn((agent, t), late, "agents.csv:%d: t = %r after %r, not logged late"
                              % (n, t, newest))
            newest = max(newest, t)
            self.assertGreater(t, last.get(agent, -1.0), "agents.csv:%d: agent %d" % (n, agent))
            last[agent] = t
        self.assertEqual(sorted(last), [1, 2, 3, 4, 5, 6])
        times = [float(r["t"]) for r in leaders]
        self.assertEqual(times, sorted(times), "leaders.csv out of time order")
        # What a kill loses: the reorder window, the flush period (250 ms), the daemon's
        # loop (100 ms) and a report's own step (one period); a second on top of the window
        # bounds them on a loaded machine.
        for name, newest_t in (("agents.csv", newest), ("leaders.csv", times[-1])):
            age = kill_t - newest_t
            print("%s: last row t = %.3f s, %.3f s before the kill at t = %.3f s"
                  % (name, newest_t, age, kill_t), file=sys.stderr)
            self.assertLessEqual(age, self.WINDOW_S + 1.0, name)
            self.assertGreater(age, 0.0, name)
        # Every agent at (nearly) every leader period up to there: best effort may lose a
        # sample now and then, not the recording.
        periods = int(newest * self.RATE_HZ)
        for agent in range(1, 7):
            seen = {int(float(r["t"]) * self.RATE_HZ) for r in agents if int(r["agent"]) == agent}
            self.assertGreaterEqual(len(seen), 0.8 * periods, "agent %d" % agent)

        doc, ahead = mcap_check.check_partial_mcap(self, run.run_dir)
        print("run.mcap: %d agent rows, %d beyond agents.csv" % (len(doc["agents"]), ahead),
              file=sys.stderr)
        self.assertLessEqual(ahead, 6 * self.RATE_HZ, "run.mcap more than a second ahead")
        self.assertGreater(len(doc["leaders"]), 0)
class LeaderRestartTest(unittest.TestCase):
    """Issue #12: a realtime run (6 agents, 20 Hz) loses its leader to SIGKILL at t ~ 5 s.
    The coordinator keeps running, the agents brake (no_leaders) to a standstill, and
    `swarm restart leader` 3 s later resumes the virtual structure from the lost leader's
    last tick: ticks and t continue (no jump back to 0, none forward by the outage), the
    epoch is kept, and the agents converge again."""

    SCENARIO = os.path.join(CONFIG, "table1_hexagon.yaml")
    RATE = 20
    BRAKE_TIMEOUT_S = 1.0     # agent_main.cpp's kLeaderTimeout
    FALLBACK_ACCEL = 5.0      # the scenario's fallback_accel_max (the default), m/s^2

    def test_killed_leader_is_resumed_from_its_checkpoint(self):
        run = Run(self, self.SCENARIO, ["--clock", "realtime", "--rate", str(self.RATE)],
                  domain_for(21))
        checkpoint_path = os.path.join(run.run_dir, "leader.checkpoint")
        try:
            run.wait_for(lambda s: s["alive"] == 6 and s["leader"] and s["leader"]["t"] >= 5.0,
                         90, "6 agents and the leader at t = 5 s")
            lost = [r for r in runs.recorded(run.info) if r.role == "leader"][0]
            self.assertTrue(Proc.of_recorded(lost).send(signal.SIGKILL), "the leader was not ours")
            killed_at = time.monotonic()
            self.assertTrue(run.wait_exit(lost.pid, 10), "the leader survived SIGKILL")
            braking = run.wait_for(
                lambda s: all(a.get("mode") == "no_leaders" for a in s["agents"]), 10,
                "every agent braking (no_leaders)")
            self.assertEqual(braking["alive"], 6, "the agents keep running")
            # The coordinator says so within the leader's 1 s lease, and keeps serving.
            run.wait_for(lambda s: s["leader"]["lost"], 3, "the status: leader lost")
            self.assertLess(time.monotonic() - killed_at, 10)
            self.assertIn("leader: LOST", run.cli("status").stdout)
            with open(checkpoint_path) as f:
                saved = json.load(f)
            # Saved before each tick went out: no one has seen a later tick.
            self.assertGreaterEqual(saved["tick"], braking["leader"]["tick"])
            self.assertGreater(saved["t"], 4.9)
            time.sleep(max(0.0, killed_at + 3.0 - time.monotonic()))
            restarted_at = time.monotonic()
            out = subprocess.run([SWARM, "restart", "leader", "--run-dir", run.run_dir],
                                 env=run.env, capture_output=True, text=True, timeout=60)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("leader restarted", out.stdout)
            run.info = runs.read_run(run.run_dir)   # `down` must stop the new leader
            self.assertNotEqual(run.info["pids"]["leader"], lost.pid)
            self.assertEqual(run.info["leader_restarts"][0]["lost_pid"], lost.pid)
            resumed = run.wait_for(lambda s: s["leader"]["tick"] > saved["tick"], 30,
                                   "ticks of the resumed leader")
            # The structure paused while the leader was down, the run's clock did not: t goes
            # on from the saved t by the time since the kill (the skipped ticks), not from 0.
            self.assertEqual(resumed["leader"]["epoch"], saved["epochs"]["in_force"])
            self.assertGreater(resumed["leader"]["t"] - saved["t"], restarted_at - killed_at - 1.0)
            self.assertLessEqual(resumed["leader"]["t"] - saved["t"],
                                 time.monotonic() - killed_at + 0.5)
            # The gap in leaders.csv: from the kill to the resumed leader's first tick.
            outage_s = (restarted_at - killed_at - 1.0, time.monotonic() - killed_at + 1.0)
            tracking = run.wait_for(
                lambda s: s["alive"] == 6 and all(
                    a.get("mode") != "no_leaders" and a.get("pos_err", 1e9) < 0.1
                    for a in s["agents"]),
                60, "6 agents tracking the resumed leader below 0.1 m")
            self.assertGreater(tracking["leader"]["tick"], saved["tick"])
            self.assertFalse(tracking["leader"]["lost"])
        finally:
            run.down()
        # The loss, the brake (every member at a standstill, measured) and the return are
        # events of the recording.
        with open(os.path.join(run.run_dir, "events.csv")) as f:
            events = [row["event"] for row in csv.DictReader(f)]
        self.assertEqual([e for e in events if e.startswith("leader")],
                         ["leader_lost", "leader_back"])
        self.assertIn("braked", events)
        with open(os.path.join(run.run_dir, "leader.log")) as f:
            log = f.read()
        self.assertIn("resuming from %s after tick %d" % (checkpoint_path, saved["tick"]), log)
        last_t = self.check_leader_rows(saved, run.run_dir, outage_s)
        self.check_brake(last_t, run.run_dir)

    def check_leader_rows(self, saved, run_dir, outage_s):
        """leaders.csv across the restart: t rises by ticks (a few best-effort samples may be
        missing) and once by the outage (the run's clock went on; `outage_s`: the shortest
        and longest that gap can be), VL1 moves on continuously from where the lost leader
        left it (the structure paused). Returns the t of the lost leader's last sample."""
        rows = read_rows(os.path.join(run_dir, "leaders.csv"))
        col = {name: rows[0].index(name) for name in ("t", "vl1_x", "vl1_y")}
        leaders = [(float(r[col["t"]]), float(r[col["vl1_x"]]), float(r[col["vl1_y"]]))
                   for r in rows[1:]]
        dt = 1.0 / self.RATE
        # The checkpoint is of the tick due next (saved before it goes out, so the lost
        # leader may or may not have sent it).
        self.assertTrue(any(saved["t"] - 2 * dt < t <= saved["t"] for t, _, _ in leaders),
                        "the lost leader's last ticks")
        self.assertTrue(any(t > saved["t"] + 5 for t, _, _ in leaders), "the resumed leader's ticks")
        jumps = 0
        for (t0, x0, y0), (t1, x1, y1) in zip(leaders, leaders[1:]):
            self.assertGreater(t1, t0 + dt / 2, "leader t went back at t = %r" % t0)
            if t1 >= t0 + 10 * dt:
                # The one gap: the outage, less the resumed leader's start.
                jumps += 1
                self.assertLess(t1 - t0, outage_s[1], "leader t jumped at t = %r" % t0)
                self.assertGreater(t1 - t0, outage_s[0], "leader t at t = %r" % t0)
                self.assertLess(math.hypot(x1 - x0, y1 - y0), 10 * dt * 1.5,
                                "VL1 jumped at t = %r (the structure pauses)" % t0)
                continue
            # VL1 at 1 m/s (Table I): a tick moves it 5 cm.
            self.assertLess(math.hypot(x1 - x0, y1 - y0), (t1 - t0) * 1.5, "VL1 jumped at t = %r" % t0)
        self.assertLessEqual(jumps, 1)
        return max(t for t, _, _ in leaders if t <= saved["t"])

    def check_brake(self, last_t, run_dir):
        """agents.csv while the leader was lost: each agent brakes once the leader has been
        silent for 1 s and stops at the full fallback deceleration. Prints the time from
        the lost leader's last tick to the standstill (|v| < 0.01 m/s) per agent."""
        rows = read_rows(os.path.join(run_dir, "agents.csv"))
        col = {name: rows[0].index(name) for name in ("t", "agent", "v", "mode")}
        braking = {}
        for r in rows[1:]:
            if r[col["mode"]] == "no_leaders":
                braking.setdefault(int(r[col["agent"]]), []).append(
                    (float(r[col["t"]]), float(r[col["v"]])))
        self.assertEqual(sorted(braking), [1, 2, 3, 4, 5, 6])
        report = []
        for agent, samples in sorted(braking.items()):
            samples.sort()
            # An agent's realtime t while braking is the lost leader's last t plus the wall
            # time since that tick was due.
            start_t, start_v = samples[0]
            stop_t = next((t for t, v in samples if abs(v) < 0.01), None)
            self.assertIsNotNone(stop_t, "agent %d never stood still: %r" % (agent, samples[-1]))
            since_loss = stop_t - last_t
            report.append("agent %d: brakes %.2f s after the last tick at %.2f m/s, stands still "
                          "%.2f s after it" % (agent, start_t - last_t, start_v, since_loss))
            # A row describes where its step starts: up to 1.5 periods before the instant the
            # agent found the leader silent for 1 s.
            self.assertGreaterEqual(start_t - last_t, self.BRAKE_TIMEOUT_S - 2.0 / self.RATE)
            self.assertLess(start_t - last_t, self.BRAKE_TIMEOUT_S + 0.3)
            self.assertLess(stop_t - start_t, abs(start_v) / self.FALLBACK_ACCEL + 0.2, report[-1])
        sys.stderr.write("leader lost at t = %.2f s:\n  %s\n" % (last_t, "\n  ".join(report)))


class CoordinatorRestartTest(unittest.TestCase):
    """Issue #12: a realtime run (the Table I hexagon, 6 agents, 20 Hz) reshaped to a line
    from the CLI, its coordinator then SIGKILLed at t ~ 7 s and `swarm restart coordinator`
    3 s later. The restarted one rebuilds its state from RUN/coordinator.journal and the
    live agents: the status names epoch 1 (line) and six members, and a reshape to a
    triangle is taken as epoch 2 (a coordinator starting afresh would offer epoch 1, which
    the leader refuses). The recording goes on in the same files: nothing written before
    the kill is lost or written twice, the gap is marked (events coordinator_restarted and
    recording_resumed, summary.json "recording.gaps" from the newest row before the kill
    to the first one after), every agent is recorded at every period outside it, and the
    run ends normally with summary.json over the whole run."""

    SCENARIO = os.path.join(CONFIG, "table1_hexagon.yaml")
    RATE = 20
    KILL_AT_S = 7.0
    OUTAGE_S = 3.0

    def test_a_restarted_coordinator_takes_over_the_run(self):
        started = time.monotonic()
        run = Run(self, self.SCENARIO, ["--clock", "realtime", "--rate", str(self.RATE)],
                  domain_for(31))
        lost = next(r for r in runs.recorded(run.info) if r.role == "coordinator")
        try:
            run.wait_for(lambda s: s["alive"] == 6 and s["leader"] is not None
                         and s["leader"]["t"] >= 2.0, 60, "6 agents and the leader at t = 2 s")
            out = run.cli("reshape", "line", "--timeout", "20")
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("epoch 1", out.stdout)
            run.wait_for(lambda s: s["leader"]["t"] >= self.KILL_AT_S
                         and all(a.get("epoch") == 1 for a in s["agents"]), 30,
                         "every agent in epoch 1 and t = %g s" % self.KILL_AT_S)
            self.assertTrue(Proc.of_recorded(lost).send(signal.SIGKILL), "not our coordinator")
            killed_at = time.monotonic()
            checkpoint = os.path.join(run.run_dir, "leader.checkpoint")
            with open(checkpoint) as f:
                kill_t = json.load(f)["t"]   # the run's time at the kill (LeaderRestartTest)
            self.assertTrue(run.wait_exit(lost.pid, 10), "the coordinator survived SIGKILL")
            before = {}
            for name in ("agents.csv", "leaders.csv", "run.mcap"):
                with open(os.path.join(run.run_dir, name), "rb") as f:
                    before[name] = f.read()
            time.sleep(max(0.0, killed_at + self.OUTAGE_S - time.monotonic()))
            with open(checkpoint) as f:
                restart_t = json.load(f)["t"]
            out = subprocess.run([SWARM, "restart", "coordinator", "--run-dir", run.run_dir],
                                 env=run.env, capture_output=True, text=True, timeout=60)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("coordinator restarted", out.stdout)
            restarted_at = time.monotonic()
            run.info = runs.read_run(run.run_dir)   # `down` must stop the new coordinator
            self.assertEqual(run.info["coordinator_restarts"][0]["lost_pid"], lost.pid)
            self.assertNotEqual(run.info["pids"]["coordinator"], lost.pid)
            # The state rebuilt: epoch 1 (line) in force, six members heard again.
            status = run.wait_for(lambda s: s["alive"] == 6 and s["leader"] is not None
                                  and s["members"] == 6, 20, "the restarted coordinator's status")
            self.assertEqual((status["leader"]["epoch"], status["leader"]["formation"]),
                             (1, "line"))
            heard_s = time.monotonic() - restarted_at
            out = run.cli("reshape", "triangle", "--timeout", "20")
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("epoch 2", out.stdout)
            run.wait_for(lambda s: all(a.get("epoch") == 2 for a in s["agents"])
                         and s["leader"]["epoch"] == 2, 20, "every agent in epoch 2")
            time.sleep(1.0)
            out = run.cli("stop", "--timeout", "30", timeout=40)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            coordinator = run.info["pids"]["coordinator"]
            self.assertTrue(run.wait_exit(coordinator, 30), "the restarted coordinator did not end")
        finally:
            run.down()
        wall = time.monotonic() - started
        d = run.run_dir
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual([c["formation"] for c in summary["formation_changes"]],
                         ["hexagon", "line", "triangle"])
        self.assertEqual(len(summary["agents"]), 6)
        recording = summary["recording"]
        self.assertEqual(recording["mcap_files"], ["run.mcap", "run-2.mcap"])
        self.assertEqual(len(recording["gaps"]), 1, recording)
        gap = recording["gaps"][0]

        # Nothing written before the kill is lost or written again: the files go on from
        # where the lost coordinator left them (a last line its kill cut would go).
        for name in ("agents.csv", "leaders.csv"):
            with open(os.path.join(d, name), "rb") as f:
                now = f.read()
            kept = before[name][:before[name].rfind(b"\n") + 1]
            self.assertTrue(now.startswith(kept), name)
        with open(os.path.join(d, "run.mcap"), "rb") as f:
            self.assertEqual(f.read(), before["run.mcap"], "run.mcap was written after the kill")
        rows = read_rows(os.path.join(d, "agents.csv"))
        col = {name: rows[0].index(name) for name in ("t", "agent")}
        kept_rows = before["agents.csv"].count(b"\n") - 1
        newest_before = max(float(r[col["t"]]) for r in rows[1:kept_rows + 1])
        leaders = [float(r[0]) for r in read_rows(os.path.join(d, "leaders.csv"))[1:]]
        leaders_before = before["leaders.csv"].count(b"\n") - 1
        newest_before = max(newest_before, max(leaders[:leaders_before]))
        # The gap: from the newest row before the kill to the instant every agent is
        # recorded again (each finds the new coordinator at its own next announcement).
        self.assertEqual(gap["start"], newest_before)
        first_after = {}
        for r in rows[kept_rows + 1:]:
            first_after.setdefault(int(r[col["agent"]]), float(r[col["t"]]))
        self.assertEqual(gap["end"], max(first_after.values()))
        with open(os.path.join(d, "events.csv")) as f:
            events = list(csv.DictReader(f))
        names = [e["event"] for e in events]
        self.assertIn("coordinator_restarted", names)
        resumed = events[names.index("recording_resumed")]
        self.assertEqual(float(resumed["t"]), gap["end"])
        self.assertGreater(names.index("recording_resumed"), names.index("coordinator_restarted"))

        # Every agent step outside the gap: the agents number their steps and none is
        # missing (`missing_agent_steps`, counted by the recorders from each agent's first
        # sample after the restart), and the one hole in an agent's rows longer than its
        # longest step (max(5 periods, 0.5 s) after a wait on a loaded machine, DdsRecorder::
        # ReorderWindowS) is the gap's: it begins at its start and ends by its end.
        period = 1.0 / self.RATE
        longest_step = max(5 * period, 0.5) + period
        holes = {}
        by_agent = {}
        for r in rows[1:]:
            by_agent.setdefault(int(r[col["agent"]]), []).append(float(r[col["t"]]))
        self.assertEqual(sorted(by_agent), [1, 2, 3, 4, 5, 6])
        for agent, ts in by_agent.items():
            self.assertEqual(ts, sorted(ts), "agent %d out of order" % agent)
            for t0, t1 in zip(ts, ts[1:]):
                if t1 - t0 <= longest_step:
                    continue
                where = "agent %d: no rows from %r to %r" % (agent, t0, t1)
                self.assertNotIn(agent, holes, where + ": a second hole")
                self.assertLessEqual(t0, gap["start"], where)
                self.assertGreater(t0, gap["start"] - longest_step, where)
                self.assertLessEqual(t1, gap["end"], where)
                holes[agent] = (t0, t1)
        self.assertEqual(sorted(holes), [1, 2, 3, 4, 5, 6], "each agent's one hole is the gap")
        self.assertEqual(recording["missing_agent_steps"], 0, recording)
        # run-2.mcap: complete, its agent rows agents.csv's after the gap.
        doc = mcap_check.read_mcap(self, os.path.join(d, "run-2.mcap"))
        self.assertTrue(doc["complete"])
        after = mcap_check.agents_csv(d)[kept_rows:]
        self.assertEqual(len(doc["agents"]), len(after))
        mcap_check.check_same_rows(self, after, doc["agents"])
        lost_steps = sum(round((t1 - t0) / period) - 1 for t0, t1 in holes.values())
        self.assertLess(kill_t - gap["start"], 0.75 + 1.0, "the rows lost before the kill")
        sys.stderr.write(
            "killed at t = %.2f s (newest row %.2f s older), restarted at t = %.2f s, every "
            "agent recorded again at t = %.2f s (%.2f s after the restart; the status whole "
            "%.1f s after `swarm restart` returned): gap %.3f .. %.3f s = %.3f s, %d agent "
            "steps in it lost; %d agents.csv rows read back, %d after; test %.1f s\n"
            % (kill_t, kill_t - gap["start"], restart_t, gap["end"], gap["end"] - restart_t,
               heard_s, gap["start"], gap["end"], gap["end"] - gap["start"], lost_steps,
               kept_rows, len(after), wall))


if __name__ == "__main__":
    unittest.main(verbosity=2)
