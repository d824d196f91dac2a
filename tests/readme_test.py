#!/usr/bin/python3
"""Every command in README.md's code blocks, run as written (ctest: readme.commands).

The commands run in the repository's root, one after the other per block, as a user
would type them: the swarm's CLI lines find the run `scripts/swarm up` started by
themselves. What the test changes, and only that:
  - where runs go: SWARM_RUNS_DIR is a temporary folder, and a `runs/...` path written
    in a command points into it, so a user's own runs/ is never touched;
  - the benchmarks get the arguments that make them short (SHORTENED below);
  - `scripts/test` is not run: it is the suite this test is part of.
Every other command must exit 0 (a `[...]` in a command would fail here: the README
writes runnable commands). At the end every process a run recorded is gone, stopped by
PID (scripts/swarm down) if a block left one.

Needs the normal build in build/ (the README's paths); run: tests/readme_test.py
"""
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), os.pardir,
                                "scripts"))
from swarmtools import paths, procfs, runs  # noqa: E402

REPO = str(paths.REPO)
README = os.path.join(REPO, "README.md")

# Commands the README shows that this test does not run, and why.
NOT_RUN = {
    "scripts/test": "the test suite this test is part of",
}
# Arguments appended to long commands (the README gives their full-length forms).
SHORTENED = {
    "build/sim/swarm-bench-sim": ["--benchmark_filter=/6$", "--benchmark_min_time=0.05"],
    "build/coordinator/swarm-bench-assign": ["--benchmark_filter=/100$",
                                             "--benchmark_min_time=0.05"],
    "scripts/bench_swarm": ["--sizes", "4", "--discovery", "star,mesh", "--settle", "2",
                            "--measure", "2"],
    "scripts/bench_fidelity": ["--only", "polygon30", "--duration", "5"],
}
TIMEOUT_S = 300


def readme_blocks(text):
    """The ```sh blocks of the README: lists of (line number, command)."""
    blocks, current, lang = [], None, None
    for number, line in enumerate(text.splitlines(), 1):
        fence = re.match(r"^```(\w*)\s*$", line)
        if fence:
            if current is None:
                lang, current = fence.group(1), []
            else:
                if lang == "sh":
                    blocks.append(current)
                current = None
            continue
        if current is not None and line.strip():
            command = line.split(" #", 1)[0].strip()  # a trailing comment
            if command and not command.startswith("#"):
                current.append((number, command))
    return blocks


class ReadmeCommandsTest(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp(prefix="swarm-readme-")
        self.runs = os.path.join(self.work, "runs")
        os.makedirs(self.runs)
        self.env = dict(os.environ, SWARM_RUNS_DIR=self.runs)
        for name in ("SWARM_DOMAIN", "SWARM_DISCOVERY", "CYCLONEDDS_URI"):
            self.env.pop(name, None)

    def tearDown(self):
        # Whatever a failed block left running: down by PID, then nothing may survive.
        survivors = []
        for run_dir in self.run_dirs():
            subprocess.run([str(paths.SWARM), "down", "--run-dir", run_dir], env=self.env,
                           capture_output=True, timeout=120)
            info = runs.read_run(run_dir)
            deadline = time.monotonic() + 15
            alive = [p for p in runs.recorded_pids(info) if procfs.alive(p)]
            while alive and time.monotonic() < deadline:
                time.sleep(0.2)
                alive = [p for p in alive if procfs.alive(p)]
            survivors += alive
        subprocess.run(["rm", "-rf", self.work], check=False)
        self.assertEqual(survivors, [], "processes survived the README's commands")

    def run_dirs(self):
        found = []
        for root, _, files in os.walk(self.runs):
            if "run.json" in files:
                found.append(root)
        return found

    def command_line(self, command):
        words = shlex.split(command)
        words = [re.sub(r"^runs/", self.runs + "/", w) for w in words]
        if words[0] == "scripts/demo" and len(words) == 1:
            words.append(os.path.join(self.runs, "demo"))  # its default is runs/demo
        words += SHORTENED.get(words[0], [])
        return words

    def test_every_command_works_as_written(self):
        with open(README) as f:
            blocks = readme_blocks(f.read())
        self.assertGreaterEqual(len(blocks), 4, "README.md has lost its code blocks")
        ran = 0
        for block in blocks:
            for number, command in block:
                words = shlex.split(command)
                if words[0] in NOT_RUN:
                    continue
                with self.subTest(line=number, command=command):
                    started = time.monotonic()
                    out = subprocess.run(self.command_line(command), cwd=REPO, env=self.env,
                                         capture_output=True, text=True, timeout=TIMEOUT_S)
                    print("README.md:%d (%.1f s, exit %d): %s" % (
                        number, time.monotonic() - started, out.returncode, command),
                        file=sys.stderr)
                    self.assertEqual(out.returncode, 0, "README.md:%d `%s` exited %d:\n%s\n%s"
                                     % (number, command, out.returncode, out.stdout[-3000:],
                                        out.stderr[-3000:]))
                    ran += 1
        self.assertGreater(ran, 10)


if __name__ == "__main__":
    unittest.main(verbosity=2)
