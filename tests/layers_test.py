#!/usr/bin/env python3
"""The layers of docs/design.md, checked on the sources: no lower layer includes a higher
one, layer 0 (the math) includes no middleware, parser or CLI header, and yaml-cpp stays in
the scenario loader. Run: /usr/bin/python3 tests/layers_test.py (from anywhere)."""

import os
import re
import subprocess
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))

# Each library folder (or file group) and what it may include from the repository.
MATH = ["agent/control", "leader/structure", "coordinator/plan"]
ALLOWED = {
    "agent/control": [],
    "leader/structure": ["agent/control"],
    # The leader's checkpoint file (JSON) over the structure's state: no DDS.
    "leader/checkpoint": MATH,
    "coordinator/plan": ["agent/control"],
    # The coordinator's journal (JSON Lines) over the plan's formations and membership:
    # no DDS, as the leader's checkpoint.
    "coordinator/journal": MATH,
    "config/scenario": MATH,
    "agent/setup": MATH + ["config/scenario"],
    # The generic Cyclone layer knows nothing of the swarm; the swarm's topics, QoS,
    # requests and wire conversions know the math, not the scenario; only the process
    # support loads one.
    "idl/dds": [],
    "idl": MATH + ["idl/dds"],
    "idl/shell": MATH + ["config/scenario", "idl", "idl/dds"],
    "sim/record": MATH + ["config/scenario"],
    "sim/runner": MATH + ["config/scenario", "agent/setup", "sim/record"],
    # The live view's model, JSON and page, and the replay of a run folder: no DDS and
    # no HTTP (the server is coordinator/process/view_server).
    "coordinator/view": MATH,
}
# Layer-2 libraries that must stay free of the middleware and the HTTP server.
NO_MIDDLEWARE = {"coordinator/view": re.compile(r"^(dds/|httplib|swarm\.h)")}
PROCESSES = ["agent/process", "leader/process", "coordinator/process", "sim/process"]
LIBRARIES = list(ALLOWED) + ["tests"]
# Headers that are not the math's business (system includes).
FOREIGN = re.compile(r"^(dds/|yaml-cpp/|nlohmann/|CLI/|httplib|spdlog/|swarm\.h)")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
# The generated IDL header: part of idl/.
GENERATED = {"swarm.h": "idl"}


def unit_of(path):
    """The layer unit of a repository path, or None for files outside the layered tree
    (test_every_source_has_a_layer keeps that to files that are not sources)."""
    if path.startswith("idl/"):
        name = os.path.basename(path)
        if name.startswith(("shell", "signals", "log.", "command_line")):
            return "idl/shell"
        return "idl/dds" if name.startswith(("dds.", "discovery.", "command_ledger.")) else "idl"
    for unit in PROCESSES + list(ALLOWED) + ["tests"]:
        if path.startswith(unit + "/"):
            return unit
    return None


def tracked_sources():
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                         cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [p for p in out if p.endswith((".h", ".cpp")) and os.path.exists(os.path.join(ROOT, p))]


def violations(files):
    """(file, line, message) for every include that breaks the layering. `files` maps a
    repository path to its text, so the rules can be tested on made-up files."""
    found = []
    for path, text in sorted(files.items()):
        unit = unit_of(path)
        if unit is None or unit == "tests":
            continue
        for m in INCLUDE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            kind, target = m.group(1), m.group(2)
            target_unit = GENERATED.get(target) if kind == '"' and target in GENERATED else (
                unit_of(target) if kind == '"' else None)
            if kind == "<" or target_unit is None:
                if unit in MATH and FOREIGN.match(target):
                    found.append((path, line, "layer 0 (%s) includes %s" % (unit, target)))
                if unit in NO_MIDDLEWARE and NO_MIDDLEWARE[unit].match(target):
                    found.append((path, line, "%s includes %s" % (unit, target)))
                if target.startswith("yaml-cpp/") and not path.startswith(
                        ("config/scenario/scenario_loader", "config/scenario/yaml_reader")):
                    found.append((path, line, "yaml-cpp outside the scenario loader: %s" % target))
                if unit in MATH and target == "swarm.h":
                    found.append((path, line, "layer 0 (%s) includes the IDL" % unit))
                continue
            if target_unit == unit:
                continue
            if unit in PROCESSES:
                if target_unit in PROCESSES:
                    found.append((path, line, "%s includes another process's %s" % (unit, target)))
                continue
            if target_unit not in ALLOWED.get(unit, []):
                found.append((path, line, "%s may not include %s (%s)" % (unit, target, target_unit)))
    return found


def math_test_violations(files, math_headers):
    """A test of a layer-0 source (tests/X_test.cpp for a layer-0 X.h) stays in layer 0:
    no scenario loader, runner or middleware, so the math's tests never link YAML or start
    DDS. `math_headers` maps X to its header. (file, line, message) per offending include."""
    found = []
    for path, text in sorted(files.items()):
        name = os.path.basename(path)
        if not (path.startswith("tests/") and name.endswith("_test.cpp")):
            continue
        if name[:-len("_test.cpp")] not in math_headers:
            continue
        for m in INCLUDE.finditer(text):
            target = m.group(2)
            if m.group(1) != '"' or target.startswith("tests/support/"):
                continue
            if unit_of(target) not in MATH:
                line = text.count("\n", 0, m.start()) + 1
                found.append((path, line, "a layer-0 test includes %s" % target))
    return found


class LayersTest(unittest.TestCase):
    def test_the_tree_keeps_its_layers(self):
        files = {}
        for p in tracked_sources():
            with open(os.path.join(ROOT, p), encoding="utf-8", errors="replace") as f:
                files[p] = f.read()
        self.assertGreater(len(files), 50, "the scan found too few sources")
        bad = violations(files)
        self.assertEqual(bad, [], "\n".join("%s:%d: %s" % v for v in bad))

    def test_the_math_tests_stay_in_layer_0(self):
        files = {}
        for p in tracked_sources():
            if p.startswith("tests/"):
                with open(os.path.join(ROOT, p), encoding="utf-8", errors="replace") as f:
                    files[p] = f.read()
        math_headers = {os.path.basename(p)[:-2]: p for p in tracked_sources()
                        if p.endswith(".h") and unit_of(p) in MATH}
        self.assertIn("robust_redesign", math_headers)
        bad = math_test_violations(files, math_headers)
        self.assertEqual(bad, [], "\n".join("%s:%d: %s" % v for v in bad))
        made_up = {"tests/x_test.cpp": '#include "agent/control/x.h"\n#include "sim/runner/simulation.h"\n',
                   "tests/y_test.cpp": '#include "sim/runner/simulation.h"\n#include "agent/control/x.h"\n'}
        self.assertEqual([(p, l) for p, l, _ in math_test_violations(made_up, {"x": "agent/control/x.h"})],
                         [("tests/x_test.cpp", 2)])

    def test_every_source_has_a_layer(self):
        # A new folder must be given its place here before its includes are checked.
        homeless = [p for p in tracked_sources() if unit_of(p) is None]
        self.assertEqual(homeless, [], "sources outside every layer: %s" % homeless)

    def test_the_rules_catch_what_they_should(self):
        bad = violations({
            "agent/control/a.h": '#include "sim/runner/simulation.h"\n#include <dds/dds.h>\n',
            "idl/wire.cpp": '#include "sim/record/run_recorder.h"\n',
            "idl/dds.h": '#include "idl/topics.h"\n',
            "config/scenario/scenario.h": '#include "idl/dds.h"\n#include <yaml-cpp/yaml.h>\n',
            "agent/process/agent_main.cpp": '#include "leader/process/x.h"\n#include "idl/dds.h"\n',
            "sim/record/r.h": '#include "sim/runner/simulation.h"\n',
            "leader/structure/v.h": '#include "agent/control/geometry.h"\n',
            "coordinator/view/m.h": '#include <httplib.h>\n#include "idl/wire.h"\n'
                                    '#include "coordinator/plan/formation.h"\n',
        })
        where = sorted((p, l) for p, l, _ in bad)
        self.assertEqual(where, [("agent/control/a.h", 1), ("agent/control/a.h", 2),
                                 ("agent/process/agent_main.cpp", 1),
                                 ("config/scenario/scenario.h", 1),
                                 ("config/scenario/scenario.h", 2),
                                 ("coordinator/view/m.h", 1), ("coordinator/view/m.h", 2),
                                 ("idl/dds.h", 1), ("idl/wire.cpp", 1),
                                 ("sim/record/r.h", 1)], bad)


if __name__ == "__main__":
    unittest.main()
