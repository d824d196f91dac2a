"""Checks a run folder's run.mcap against its agents.csv, through tests/mcap/read_mcap.mjs
(@mcap/core, a reader swarmform did not write). Used by tests/mcap/run_mcap_test.py
(swarm-sim) and tests/multiprocess/test_swarm.py (a lockstep DDS run). Standard library
only; needs node and `scripts/setup` (npm ci in tests/mcap)."""

import csv
import json
import math
import os
import shutil
import subprocess

HERE = os.path.dirname(os.path.realpath(__file__))
READER = os.path.join(HERE, "read_mcap.mjs")
MODULES = os.path.join(HERE, "node_modules")
SCENE_TOPICS = ("/scene/agents", "/scene/slots", "/scene/leaders")


def node():
    """/usr/bin/node, or node on PATH; None when neither exists."""
    return "/usr/bin/node" if os.access("/usr/bin/node", os.X_OK) else shutil.which("node")


def read_mcap(test, path, partial=False):
    """The JSON document read_mcap.mjs prints for `path` (`partial`: --partial, a file
    without its footer is read too). Fails the test (never skips it) when node or the
    reader's packages are missing."""
    exe = node()
    test.assertIsNotNone(exe, "node is not installed: run scripts/setup")
    test.assertTrue(os.path.isdir(os.path.join(MODULES, "@mcap", "core")),
                    "%s has no @mcap/core: run scripts/setup (npm ci in tests/mcap)" % MODULES)
    cmd = [exe, READER, path] + (["--partial"] if partial else [])
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    test.assertEqual(out.returncode, 0, "read_mcap.mjs %s failed:\n%s" % (path, out.stderr))
    return json.loads(out.stdout)


def agents_csv(run_dir):
    with open(os.path.join(run_dir, "agents.csv"), newline="") as f:
        return list(csv.DictReader(f))


def same_number(csv_text, value):
    """A %.17g CSV field and a JSON number are the same double (JSON null: NaN)."""
    x = float(csv_text)
    if value is None:
        return math.isnan(x)
    return x == value


def check_same_rows(test, rows, agents):
    """agents.csv rows (csv.DictReader) and run.mcap /swarm/agents messages, pairwise:
    the same fields (the doubles exactly), mode, detection and log time."""
    numeric = [c for c in rows[0] if c not in ("agent", "mode", "detected")]
    for i, (row, msg) in enumerate(zip(rows, agents)):
        where = "agents.csv row %d" % (i + 1)
        test.assertEqual(int(row["agent"]), msg["agent"], where)
        for column in numeric:
            test.assertTrue(same_number(row[column], msg[column]),
                            "%s: %s = %s in agents.csv, %r in run.mcap"
                            % (where, column, row[column], msg[column]))
        mode = msg["mode"] + ("+sat" if msg["saturated"] else "")
        test.assertEqual(row["mode"], mode, where)
        if "detected" in row:
            test.assertEqual(row["detected"] == "1", msg["detected"], where)
        test.assertEqual(msg["log_time"], round(float(row["t"]) * 1e9), where)
        test.assertEqual(msg["publish_time"], msg["log_time"], where)


def check_partial_mcap(test, run_dir):
    """The run.mcap of a recording whose writer was killed: the stream reader reads it to
    its last record (no footer, nothing cut), and agents.csv as flushed is a prefix of its
    /swarm/agents messages, row for row (the recorder flushes run.mcap first). Returns
    (the document, how many more rows run.mcap has)."""
    doc = read_mcap(test, os.path.join(run_dir, "run.mcap"), partial=True)
    test.assertFalse(doc["complete"], "run.mcap of a killed recording has a footer")
    test.assertEqual(doc["bytes_remaining"], 0, "run.mcap ends in the middle of a record")
    rows = agents_csv(run_dir)
    agents = doc["agents"]
    test.assertGreater(len(rows), 0)
    test.assertGreaterEqual(len(agents), len(rows), "run.mcap has fewer rows than agents.csv")
    check_same_rows(test, rows, agents[:len(rows)])
    return doc, len(agents) - len(rows)


def check_run_mcap(test, run_dir, agent_count):
    """run.mcap in `run_dir` reads with @mcap/core, its /swarm/agents rows equal
    agents.csv field by field (the doubles exactly), and the Foxglove scene channels carry
    Foxglove's own SceneUpdate schema with one arrow per agent. Returns the document."""
    doc = read_mcap(test, os.path.join(run_dir, "run.mcap"))
    test.assertTrue(doc["complete"])
    rows = agents_csv(run_dir)
    agents = doc["agents"]
    test.assertGreater(len(rows), 0)
    test.assertEqual(len(agents), len(rows), "run.mcap /swarm/agents vs agents.csv rows")
    check_same_rows(test, rows, agents)

    schemas = {s["name"]: s for s in doc["schemas"]}
    test.assertIn("foxglove.SceneUpdate", schemas)
    scene = schemas["foxglove.SceneUpdate"]
    test.assertEqual(scene["encoding"], "jsonschema")
    test.assertTrue(scene["foxglove_schema_matches"],
                    "run.mcap's foxglove.SceneUpdate schema differs from @foxglove/schemas'")
    channels = {c["topic"]: c for c in doc["channels"]}
    for topic in ("/swarm/agents", "/swarm/leaders") + SCENE_TOPICS:
        test.assertIn(topic, channels)
        test.assertEqual(channels[topic]["message_encoding"], "json", topic)
        test.assertTrue(channels[topic]["sequences_consecutive"], topic)
    for topic in SCENE_TOPICS:
        test.assertEqual(channels[topic]["schema"], "foxglove.SceneUpdate", topic)
        test.assertGreater(channels[topic]["messages"], 0, topic)

    # Every agent has one arrow entity, at its agents.csv pose of that instant.
    by_time = {(msg["log_time"], msg["agent"]): msg for msg in agents}
    seen = set()
    for update in doc["scene"]["/scene/agents"]:
        for e in update["entities"]:
            test.assertEqual(e["frame_id"], "world")
            test.assertEqual(e["timestamp_ns"], update["log_time"])
            test.assertEqual(len(e["arrows"]), 1, e["id"])
            agent = int(e["id"].split("/")[1])
            seen.add(agent)
            msg = by_time[(update["log_time"], agent)]
            pose = e["arrows"][0]["pose"]
            test.assertAlmostEqual(pose["position"]["x"], msg["x"], delta=1e-6)
            test.assertAlmostEqual(pose["position"]["y"], msg["y"], delta=1e-6)
            q = pose["orientation"]
            yaw = math.atan2(2 * (q["w"] * q["z"] + q["x"] * q["y"]),
                             1 - 2 * (q["y"] ** 2 + q["z"] ** 2))
            test.assertAlmostEqual(math.remainder(yaw - msg["theta"], 2 * math.pi), 0.0,
                                   delta=1e-9)
        test.assertEqual(len({e["id"] for e in update["entities"]}), len(update["entities"]))
    test.assertEqual(seen, set(range(1, agent_count + 1)), "one arrow entity per agent")
    slot_ids = {e["id"] for u in doc["scene"]["/scene/slots"] for e in u["entities"]}
    test.assertEqual(slot_ids, {"slot/%d" % i for i in range(1, agent_count + 1)})
    leader_ids = {e["id"] for u in doc["scene"]["/scene/leaders"] for e in u["entities"]}
    test.assertEqual(leader_ids, {"vl1", "vl2", "vl1_vl2"})

    # The summary the indexed reader found matches the data section.
    summary = doc["summary"]
    test.assertEqual(sorted(c["topic"] for c in summary["channels"]), sorted(channels))
    stats = summary["statistics"]
    test.assertEqual(stats["message_count"], sum(c["messages"] for c in channels.values()))
    for c in channels.values():
        test.assertEqual(stats["channel_message_counts"][str(c["id"])], c["messages"])
    test.assertEqual(stats["message_start_time"], min(m["log_time"] for m in agents))
    return doc
