#!/usr/bin/python3
"""swarm-sim's run.mcap read back with @mcap/core (tests/mcap/read_mcap.mjs): the decoded
agent rows equal agents.csv, the Foxglove scene draws one arrow per agent and each slot
where eq. 2.3 puts it, for a 2D and a 3D run; a truncated file is refused. ctest label
unit (runs swarm-sim in process, a few seconds). SWARM_SIM_EXE names the swarm-sim binary.
"""

import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import mcap_check  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SIM = os.environ.get("SWARM_SIM_EXE", os.path.join(REPO, "build", "sim", "swarm-sim"))


class RunMcapTest(unittest.TestCase):
    def run_sim(self, config, old, new):
        """swarm-sim on a copy of config/CONFIG with `old` (which must occur) replaced by
        `new`; returns the run folder."""
        with open(os.path.join(REPO, "config", config)) as f:
            text = f.read()
        self.assertIn(old, text)
        folder = tempfile.mkdtemp(prefix="swarm-mcap-test-")
        self.addCleanup(shutil.rmtree, folder, True)
        scenario = os.path.join(folder, config)
        with open(scenario, "w") as f:
            f.write(text.replace(old, new))
        out_dir = os.path.join(folder, "run")
        out = subprocess.run([SIM, scenario, "--out", out_dir, "--no-plots", "-q"],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        return out_dir

    def test_2d_run_reads_back_equal_to_agents_csv(self):
        run_dir = self.run_sim("table1_hexagon.yaml", "duration: 60", "duration: 4")
        doc = mcap_check.check_run_mcap(self, run_dir, 6)
        schemas = {s["name"]: s for s in doc["schemas"]}
        self.assertEqual(schemas["swarm.AgentState"]["encoding"], "jsonschema")
        self.assertEqual(schemas["swarm.AgentState"]["fields"],
                         ["t", "agent", "epoch", "x", "y", "theta", "v", "omega", "u", "e_l",
                          "e_theta", "pos_err", "mode", "saturated", "detected"])
        with open(os.path.join(run_dir, "leaders.csv")) as f:
            self.assertEqual(len(doc["leaders"]), len(f.readlines()) - 1)
        # The slot cube is where the agent should be: its distance to the agent's arrow
        # is the agent's pos_err (both to the rounding of the scene's micrometre).
        rows = {(a["log_time"], a["agent"]): a for a in doc["agents"]}
        slots = 0
        for update in doc["scene"]["/scene/slots"]:
            for e in update["entities"]:
                agent = rows[(update["log_time"], int(e["id"].split("/")[1]))]
                p = e["cubes"][0]["pose"]["position"]
                distance = math.hypot(p["x"] - agent["x"], p["y"] - agent["y"])
                self.assertAlmostEqual(distance, agent["pos_err"], delta=2e-6)
                slots += 1
        # One scene update per scene period of the 4 s run (and the first at t = 0).
        self.assertEqual(slots, 6 * len(doc["scene"]["/scene/agents"]))
        self.assertEqual(len(doc["scene"]["/scene/agents"]), 4 / 0.05 + 1)

    def test_3d_run_reads_back_equal_to_agents_csv(self):
        run_dir = self.run_sim("climbing_octahedron_short.yaml", "duration: 15", "duration: 10")
        doc = mcap_check.check_run_mcap(self, run_dir, 6)
        names = [s["name"] for s in doc["schemas"]]
        self.assertEqual(names, ["swarm.AgentState3D", "swarm.LeaderState3D",
                                 "foxglove.SceneUpdate"])
        rows = {(a["log_time"], a["agent"]): a for a in doc["agents"]}
        for update in doc["scene"]["/scene/agents"]:
            for e in update["entities"]:
                agent = rows[(update["log_time"], int(e["id"].split("/")[1]))]
                pose = e["arrows"][0]["pose"]
                self.assertAlmostEqual(pose["position"]["z"], agent["z"], delta=1e-6)
                q = pose["orientation"]
                # The arrow's x axis is the velocity direction: heading and climb angle.
                climb = math.asin(2 * (q["x"] * q["z"] - q["w"] * q["y"]))
                self.assertAlmostEqual(climb, agent["phi"], delta=1e-9)
        for update in doc["scene"]["/scene/slots"]:
            for e in update["entities"]:
                agent = rows[(update["log_time"], int(e["id"].split("/")[1]))]
                p = e["cubes"][0]["pose"]["position"]
                error = math.dist((agent["x"], agent["y"], agent["z"]), (p["x"], p["y"], p["z"]))
                self.assertAlmostEqual(error, agent["pos_err"], delta=2e-6)

    def test_a_file_without_its_footer_reads_to_its_last_record(self):
        # A killed writer's file: the data section up to a record boundary, no DataEnd,
        # summary or footer. --partial reads it; a record cut short is still refused.
        run_dir = self.run_sim("table1_hexagon.yaml", "duration: 60", "duration: 1")
        path = os.path.join(run_dir, "run.mcap")
        with open(path, "rb") as f:
            data = f.read()
        complete = mcap_check.read_mcap(self, path)
        # Footer: opcode, length, summary_start (u64), ... then the 8-byte magic.
        footer = data[-8 - 29:-8]
        self.assertEqual(footer[0], 0x02)
        summary_start = int.from_bytes(footer[9:17], "little")
        data_end = summary_start - 13  # DataEnd: opcode, length, CRC (u32)
        self.assertEqual(data[data_end], 0x0F)
        with open(path, "wb") as f:
            f.write(data[:data_end])
        doc = mcap_check.read_mcap(self, path, partial=True)
        self.assertFalse(doc["complete"])
        self.assertEqual(doc["bytes_remaining"], 0)
        self.assertIsNone(doc["summary"])
        self.assertEqual(doc["agents"], complete["agents"])
        mcap_check.check_partial_mcap(self, run_dir)
        with open(path, "wb") as f:
            f.write(data[:data_end - 5])
        out = subprocess.run([mcap_check.node(), mcap_check.READER, path, "--partial"],
                             capture_output=True, text=True, timeout=60)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("cut record", out.stderr)

    def test_a_truncated_file_is_refused(self):
        run_dir = self.run_sim("table1_hexagon.yaml", "duration: 60", "duration: 1")
        path = os.path.join(run_dir, "run.mcap")
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[:-40])  # footer and closing magic lost
        out = subprocess.run([mcap_check.node(), mcap_check.READER, path],
                             capture_output=True, text=True, timeout=60)
        self.assertNotEqual(out.returncode, 0)


if __name__ == "__main__":
    unittest.main()
