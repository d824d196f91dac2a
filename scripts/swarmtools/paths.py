"""Where things are: the repository, the binaries, the runs dir."""

import os
from pathlib import Path

# scripts/swarmtools/paths.py -> the repository root (symlinks resolved).
REPO = Path(__file__).resolve().parent.parent.parent
SCRIPTS = REPO / "scripts"
SWARM = SCRIPTS / "swarm"

ROLES = ("coordinator", "agent", "leader", "target")
BINARY = {"coordinator": "swarm-coordinator", "agent": "swarm-agent", "leader": "swarm-leader",
          "target": "swarm-target", "sim": "swarm-sim"}
BINARY_DIR = {"coordinator": "coordinator", "agent": "agent", "leader": "leader",
              "target": "sim", "sim": "sim"}
# Tools that are not a role of a run (not in bin_paths()): the DDS floor probe.
TOOL = {"probe": ("sim", "swarm-dds-probe")}


def bin_dir():
    """SWARM_BIN_DIR, default <repo>/build."""
    return Path(os.environ.get("SWARM_BIN_DIR") or REPO / "build")


def bin_path(name, base=None):
    """The binary of a role (BINARY) or a tool (TOOL) under `base` (default bin_dir())."""
    base = Path(base) if base is not None else bin_dir()
    if name in BINARY:
        return base / BINARY_DIR[name] / BINARY[name]
    sub, exe = TOOL[name]
    return base / sub / exe


def bin_paths(base=None):
    """{role: path} of every binary `swarm up` needs (roles and swarm-sim)."""
    return {role: bin_path(role, base) for role in BINARY}


def runs_dir():
    """SWARM_RUNS_DIR, default <repo>/runs: default run dirs and the `current` link."""
    return Path(os.environ.get("SWARM_RUNS_DIR") or REPO / "runs")
