"""Run directories: run.json, <runs>/current, and the processes a run recorded.

run.json (written by `swarm up`) holds, among the run's settings, "pids" and
"start_times": {"coordinator": int, "leader": int, ["target": int,] "agents": {"1": int,
...}}, the start times being /proc/PID/stat's starttime (clock ticks since boot). A
recorded PID is the run's process only while its start time and command line still match
(is_ours): PIDs are recycled.
"""

import collections
import datetime
import json
import os
from pathlib import Path

from . import paths, procfs
from .errors import Fail

RUN_JSON = "run.json"

Recorded = collections.namedtuple("Recorded", "role name binary pid start")
Recorded.__doc__ = """One process recorded in run.json: role, name ("agent-3"), the
basename of its binary, pid, start time (clock ticks, or None if not recorded)."""


# ---------------------------------------------------------------------------- run.json

def read_run(run_dir):
    """run.json of `run_dir` as a dict; Fail if missing, unreadable or without "pids"."""
    path = Path(run_dir) / RUN_JSON
    try:
        with open(path) as f:
            run = json.load(f)
    except FileNotFoundError:
        raise Fail(f"{path} not found: not a swarm run dir")
    except (OSError, ValueError) as e:
        raise Fail(f"cannot read {path}: {e}")
    if not isinstance(run, dict) or not isinstance(run.get("pids"), dict):
        raise Fail(f"{path}: no 'pids' object")
    return run


def write_run(run_dir, run):
    """Write run.json atomically (a temporary file renamed over it)."""
    run_dir = Path(run_dir)
    path = run_dir / RUN_JSON
    tmp = run_dir / f".run.json.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        json.dump(run, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)


# ---------------------------------------------------------------------------- processes

def is_ours(pid, start, binary):
    """True if PID is alive (not a zombie), started at `start` and runs `binary`.

    `binary` must be the basename of one command-line word: argv[0] for the real
    executables, argv[1] for an interpreted stand-in (python3 .../swarm-agent)."""
    if not isinstance(pid, int) or pid <= 1 or not isinstance(start, int):
        return False
    st = procfs.stat(pid)
    if st is None or st.state in procfs.DEAD_STATES:
        return False
    if st.starttime != start:
        return False
    return any(os.path.basename(a) == binary for a in procfs.cmdline(pid))


def _agent_order(k):
    return int(k) if str(k).isdigit() else 0


def recorded(run):
    """The processes in run.json, in spawn order (coordinator, agents by id, target,
    leader); entries without an integer pid are left out."""
    pids = run.get("pids") or {}
    starts = run.get("start_times") or {}
    out = []

    def add(role, name, pid, start):
        if isinstance(pid, int):
            out.append(Recorded(role, name, paths.BINARY[role], pid,
                                start if isinstance(start, int) else None))

    add("coordinator", "coordinator", pids.get("coordinator"), starts.get("coordinator"))
    agents = pids.get("agents") or {}
    agent_starts = starts.get("agents") or {}
    for k in sorted(agents, key=_agent_order):
        add("agent", f"agent-{k}", agents[k], agent_starts.get(k))
    add("target", "target", pids.get("target"), starts.get("target"))
    add("leader", "leader", pids.get("leader"), starts.get("leader"))
    return out


def recorded_pids(run, roles=None):
    """The pids of recorded(run), of `roles` only if given."""
    return [r.pid for r in recorded(run) if roles is None or r.role in roles]


def run_is_live(run):
    """Some process recorded in `run` still is the one that was started."""
    return any(is_ours(r.pid, r.start, r.binary) for r in recorded(run))


def run_is_active(run):
    """run_is_live, or a launcher still starting it (recorded, alive, state "starting"):
    `up` writes run.json before it spawns the first process."""
    lp = run.get("launcher_pid")
    return run_is_live(run) or (run.get("state") == "starting" and isinstance(lp, int)
                                and lp > 1 and procfs.alive(lp))


def newest_start(run):
    """The latest recorded start time (clock ticks since boot) of the run's processes."""
    return max((r.start for r in recorded(run) if r.start is not None), default=-1)


def find_active_run(base=None):
    """The run dir of the active run under `base` (default paths.runs_dir()): the one
    <runs>/current points at if it is active (run_is_active), else the newest active one
    (by its processes' start times); None if no run is active. swarm-coordinator's CLI
    looks for the run the same way (coordinator/process/cli_requests.h, FindLiveRun), but
    needs the coordinator itself alive."""
    base = Path(base) if base is not None else paths.runs_dir()
    if not base.is_dir():
        return None

    def active(d):
        try:
            run = read_run(d)
        except Fail:
            return None
        return run if run_is_active(run) else None

    cur = base / "current"
    if cur.is_dir() and active(cur) is not None:
        return cur.resolve()
    best, best_start = None, None
    for d in base.iterdir():
        if d.name == "current" or not d.is_dir():
            continue
        run = active(d)
        if run is not None and (best is None or newest_start(run) > best_start):
            best, best_start = d.resolve(), newest_start(run)
    return best


def observed_state(run, alive):
    """The run's state as its processes show it: run.json's "state" is written by the
    launcher, which a detached run no longer has, so a "running" run whose processes have
    all exited (after `swarm-coordinator stop`, or its scenario's end) is "ended", and one
    whose coordinator is gone while others still run is "ending". `alive`: {name: bool}
    of the recorded processes."""
    state = run.get("state", "?")
    if state not in ("starting", "running"):
        return state
    if state == "starting" and run_is_active(run):
        return state
    if not any(alive.values()):
        return "ended"
    if not alive.get("coordinator", False):
        return "ending"
    return state


def live_domains(base=None):
    """{domain: run dir} of the live runs under `base` (default paths.runs_dir())."""
    used = {}
    base = Path(base) if base is not None else paths.runs_dir()
    if base.is_dir():
        for d in base.iterdir():
            if d.name == "current" or not d.is_dir():
                continue
            try:
                with open(d / RUN_JSON) as f:
                    r = json.load(f)
                if isinstance(r.get("domain"), int) and run_is_live(r):
                    used[r["domain"]] = d
            except (OSError, ValueError, AttributeError, TypeError):
                continue
    return used


# ---------------------------------------------------------------------------- run dirs

def resolve_run_dir(arg, base=None):
    """The run dir of status/down: `arg` (a path, or a name under the runs dir) or
    <runs>/current."""
    base = Path(base) if base is not None else paths.runs_dir()
    if arg:
        p = Path(arg)
        if not p.exists() and not p.is_absolute() and (base / arg).exists():
            p = base / arg
        if not p.is_dir():
            raise Fail(f"run dir {arg} does not exist")
        return p.resolve()
    cur = base / "current"
    if not cur.is_symlink() and not cur.exists():
        raise Fail(f"no current run ({cur} does not exist); pass --run-dir DIR")
    if not cur.is_dir():
        raise Fail(f"{cur} points to {os.readlink(cur)}, which is not a directory; "
                   "pass --run-dir DIR")
    return cur.resolve()


def point_current(run_dir, base=None):
    """Point <runs>/current at `run_dir` (atomically). Returns None, or why it was not
    updated (a warning; the run goes on)."""
    base = Path(base) if base is not None else paths.runs_dir()
    cur = base / "current"
    try:
        base.mkdir(parents=True, exist_ok=True)
        if cur.exists() and not cur.is_symlink():
            return f"{cur} exists and is not a symlink; not updating it"
        tmp = base / f".current.{os.getpid()}.tmp"
        if tmp.is_symlink():
            tmp.unlink()
        os.symlink(str(run_dir), tmp)
        os.replace(tmp, cur)
    except OSError as e:
        return f"cannot update {cur}: {e}"
    return None


def new_run_dir(scenario, base=None):
    """A new <runs>/<scenario name>-<YYYYmmdd-HHMMSS>[-k] directory, created."""
    base_dir = Path(base) if base is not None else paths.runs_dir()
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    name = Path(scenario).name
    if name.endswith(".yaml"):
        name = name[:-5]
    elif name.endswith(".yml"):
        name = name[:-4]
    first = base_dir / f"{name}-{stamp}"
    d, k = first, 1
    while True:
        try:
            d.mkdir(parents=True)
            return d.resolve()
        except FileExistsError:
            k += 1
            d = Path(f"{first}-{k}")
        except OSError as e:
            raise Fail(f"cannot create run dir {d}: {e}")
