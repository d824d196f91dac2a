"""swarmtools: the helpers scripts/swarm (the launcher), scripts/bench_swarm (the benchmark)
and tests/multiprocess/test_swarm.py share.

  procfs   /proc: a process's stat (state, start time, threads), command line, CPU of all
           its threads (schedstat), RSS/PSS/USS; the host's CPU ticks, UDP counters,
           ephemeral port range and load average. Parsers take the file's text, so they
           can be tested against fixtures; the readers return None (or {}) when the
           process or file is gone.
  paths    the repository, the binaries under SWARM_BIN_DIR, the runs dir.
  runs     run directories: run.json (read, atomic write), <runs>/current, new run dirs,
           the processes a run recorded and whether each still is the one started
           (PID + /proc start time + command line).
  procs    processes of a run as objects: spawning (own session, stdin /dev/null, nice),
           signalling by PID only (pidfd, after the start-time check), stopping a group
           with SIGTERM, grace, SIGKILL.
  domains  DDS domain numbers: parsing, `swarm-coordinator dds-config` (the binaries own
           the port arithmetic), the domains live runs use.
  status   `swarm-coordinator status --json` and polling it until a condition holds.

Entry points add this package's parent to sys.path (the scripts: their own directory,
symlinks resolved; the tests: <repo>/scripts relative to the test file) and import it.
Standard library only (Debian's python3).
"""

from .errors import Fail

__all__ = ["Fail"]
