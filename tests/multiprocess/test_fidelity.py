#!/usr/bin/python3
"""Realtime runs as accurate as lockstep (ctest label `multiprocess`; issue #13).

A realtime run (agents, leader and coordinator as processes on the wall clock, each agent
sub-stepping the law at the scenario's dt between leader samples) must end each formation
segment within twice the worst pos_err of the same scenario in lockstep (swarm-sim, which
a lockstep process run equals bit for bit). scripts/bench_fidelity measures the three
cases of the issue at full length; this test bounds the 30-gon's (12 agents, 20 Hz,
shortened to 25 s so that it fits the CI budget). Every process is stopped by PID.
Run one: test_fidelity.py FidelityTest
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from test_swarm import CONFIG, SIM, Run  # noqa: E402


def domain_for(offset):
    # 10..99, the multi-process range of tests/support/test_domains.h; test_swarm.py uses
    # offsets 1..30, test_membership.py 40..49, this file 50..59.
    return 10 + (os.getpid() * 7 + offset) % 90


def segments(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        return json.load(f)["segments"]


class FidelityTest(unittest.TestCase):
    RATE_HZ = 20
    AGENTS = 12
    DURATION_S = 25

    def scenario(self):
        with open(os.path.join(CONFIG, "polygon30.yaml")) as f:
            text = f.read()
        text, cut = re.subn(r"(?m)^duration: 40$", "duration: %d" % self.DURATION_S, text)
        text, counted = re.subn(r"count: 30\b", "count: %d" % self.AGENTS, text)
        self.assertEqual((cut, counted), (1, 1), "polygon30.yaml changed its layout")
        folder = tempfile.mkdtemp(prefix="swarm-test-")
        self.addCleanup(shutil.rmtree, folder, True)
        path = os.path.join(folder, "polygon12.yaml")
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_polygon_realtime_within_twice_lockstep(self):
        scenario = self.scenario()
        run = Run(self, scenario, ["--clock", "realtime", "--rate", str(self.RATE_HZ)],
                  domain_for(50))
        try:
            self.assertEqual(len(run.info["pids"]["agents"]), self.AGENTS)
            self.assertTrue(run.wait_exit(run.info["pids"]["coordinator"], 120),
                            "the run did not finish")
        finally:
            run.down()
        sim_dir = os.path.join(run.dir, "sim")
        subprocess.run([SIM, scenario, "--out", sim_dir, "--no-plots", "-q"], check=True,
                       timeout=60)
        lockstep, realtime = segments(sim_dir), segments(run.run_dir)
        self.assertEqual(len(realtime), len(lockstep), realtime)
        for lock, real in zip(lockstep, realtime):
            with self.subTest(segment=lock["formation"]):
                # About 1e-5 m at 25 s, still converging (5e-10 m by 40 s): the stale
                # leader accelerations of a constant-acceleration prediction left 2.5e-5 m
                # for good (docs/math.md section 2.4).
                self.assertLessEqual(real["worst_end_pos_err"], 2.0 * lock["worst_end_pos_err"],
                                     "realtime %s vs lockstep %s" % (real, lock))
                # The segment ran to (about) the same end: a realtime run that stopped
                # early would compare an earlier, larger error.
                self.assertGreater(real["end"], lock["end"] - 0.5)


if __name__ == "__main__":
    unittest.main()
