"""Processes started by the swarm tools: spawning, and signalling them by PID only.

A process is never looked up by name (no pkill/killall): it is signalled through its PID,
either as this program's own unreaped child (its PID cannot have been recycled) or, for
one recorded in run.json, after pidfd_open pins the PID and runs.is_ours confirms the
start time and command line.
"""

import os
import signal
import subprocess
import time

from . import procfs, runs
from .errors import Fail

KILL_WAIT_S = 3.0    # after SIGKILL, how long to wait for the process to go
POLL_S = 0.05


def spawn(cmd, env=None, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, nice=0):
    """Start `cmd` in its own session (a Ctrl-C at the terminal reaches only the
    launcher, which then stops it by PID) with stdin /dev/null; lower its priority by
    `nice` after the start (a preexec_fn would disable the fast spawn path). Returns
    (popen, start time in clock ticks or None). OSError if it cannot be started."""
    popen = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=stdout, stderr=stderr,
                             env=env, start_new_session=True, close_fds=True)
    if nice:
        try:
            os.setpriority(os.PRIO_PROCESS, popen.pid, nice)
        except OSError:
            pass   # it already exited: its exit status tells the rest
    st = procfs.stat(popen.pid)    # an unreaped child: readable even if it already exited
    return popen, (st.starttime if st else None)


class Proc:
    """One process: a child of this program (popen) or one recorded in run.json."""

    def __init__(self, role, name, binary, pid, start, log=None, popen=None):
        self.role, self.name, self.binary = role, name, binary
        self.pid, self.start, self.log, self.popen = pid, start, log, popen
        self.killed = False       # we had to SIGKILL it
        self.termed = False       # we sent it SIGTERM

    @classmethod
    def of_child(cls, role, name, popen, start=None, log=None):
        """A child started by spawn(); `binary` is its argv[0]'s basename."""
        return cls(role, name, os.path.basename(str(popen.args[0])), popen.pid, start, log,
                   popen)

    @classmethod
    def of_recorded(cls, rec, log=None):
        """A runs.Recorded process (not our child)."""
        return cls(rec.role, rec.name, rec.binary, rec.pid, rec.start, log)

    def alive(self):
        if self.popen is not None:
            return self.popen.poll() is None      # poll() reaps it
        return runs.is_ours(self.pid, self.start, self.binary)

    @property
    def returncode(self):
        return None if self.popen is None else self.popen.poll()

    def send(self, sig):
        """Signal the process if it still is ours. Returns True if a signal was sent."""
        if self.popen is not None:
            # Our own unreaped child: its PID cannot have been recycled.
            if self.popen.poll() is not None:
                return False
            try:
                os.kill(self.pid, sig)
                return True
            except ProcessLookupError:
                return False
        fd = None
        try:
            fd = os.pidfd_open(self.pid)   # pins the process: no recycling after this
        except ProcessLookupError:
            return False
        except (AttributeError, OSError):
            fd = None
        try:
            if not runs.is_ours(self.pid, self.start, self.binary):
                return False
            if fd is not None:
                signal.pidfd_send_signal(fd, sig)
            else:
                os.kill(self.pid, sig)
            return True
        except ProcessLookupError:
            return False
        except PermissionError:
            raise Fail(f"not allowed to signal {self.name} (pid {self.pid})")
        finally:
            if fd is not None:
                os.close(fd)


def _never():
    return False


def wait_gone(procs, timeout, hurry=_never, poll_s=POLL_S):
    """Wait up to `timeout` s for all of `procs` to exit (or until hurry() is true);
    returns those still alive."""
    deadline = time.monotonic() + timeout
    while True:
        alive = [p for p in procs if p.alive()]
        if not alive or time.monotonic() >= deadline or hurry():
            return alive
        time.sleep(poll_s)


def stop_group(group, grace, hurry=_never, kill_wait=KILL_WAIT_S):
    """SIGTERM every process of `group` that still is ours, give them `grace` s (none
    once hurry() is true), SIGKILL those left and wait up to `kill_wait` s for them.
    Returns how many had to be killed."""
    # A process may exit by itself meanwhile (agents do when the leader stops).
    sent = [p for p in group if p.send(signal.SIGTERM)]
    for p in sent:
        p.termed = True
    left = wait_gone(sent, 0 if hurry() else grace, hurry)
    killed = 0
    for p in left:
        if p.send(signal.SIGKILL):
            p.killed = True
            killed += 1
    wait_gone(left, kill_wait)
    return killed
