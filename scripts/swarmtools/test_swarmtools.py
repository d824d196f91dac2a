#!/usr/bin/python3
"""Unit tests of swarmtools: the /proc parsers against fixture text, run.json, process
liveness by (pid, start time) and stopping by PID on this test's own process and small
children of it. No DDS, no build; a few seconds.

  /usr/bin/python3 scripts/swarmtools/test_swarmtools.py [-v]
  cd scripts && /usr/bin/python3 -m unittest swarmtools.test_swarmtools
"""

import json
import os
import signal
import stat as stat_mode
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
from swarmtools import Fail, domains, faults, paths, procfs, procs, runs, status  # noqa: E402

# /proc/PID/stat of a process whose comm holds spaces and parentheses: fields after the
# last ')' are 3.. (state R, ppid 17, utime 111, stime 22, 9 threads, starttime 1234567).
STAT_LINE = ("4242 (swarm (agent) x)) R 17 4242 4242 0 -1 4194560 812 0 3 0 111 22 0 0 "
             "25 5 9 0 1234567 104857600 2500 18446744073709551615 1 1 0 0 0 0 0 4096 "
             "17664 0 0 0 17 1 0 0 0 0 0 0 0 0 0 0 0 0 0\n")

SMAPS_ROLLUP = """\
5653b0e2a000-7ffe51163000 ---p 00000000 00:00 0                          [rollup]
Rss:                1752 kB
Pss:                 509 kB
Pss_Dirty:           112 kB
Shared_Clean:       1584 kB
Shared_Dirty:          0 kB
Private_Clean:        56 kB
Private_Dirty:       112 kB
Referenced:         1752 kB
Swap:                  0 kB
"""

STATUS = """\
Name:\tswarm-agent
State:\tS (sleeping)
VmPeak:\t  300000 kB
VmRSS:\t   10240 kB
Threads:\t9
"""

SNMP = """\
Ip: Forwarding DefaultTTL InReceives
Ip: 2 64 101482468
Udp: InDatagrams NoPorts InErrors OutDatagrams RcvbufErrors SndbufErrors InCsumErrors IgnoredMulti MemErrors
Udp: 132664384 502019 110831863 100979415 110831863 0 0 0 0
UdpLite: InDatagrams NoPorts InErrors OutDatagrams RcvbufErrors SndbufErrors InCsumErrors IgnoredMulti MemErrors
UdpLite: 7 0 0 0 0 0 0 0 0
"""

# A stand-in for a swarm binary: a Python script named swarm-agent (so argv[1]'s basename
# is "swarm-agent", as runs.is_ours accepts for interpreted stand-ins) that ignores
# SIGTERM once it has said "ready".
STAND_IN = """\
import signal, sys, time
if "--ignore-term" in sys.argv:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
print("ready", flush=True)
time.sleep(60)
"""


def pid_max():
    with open("/proc/sys/kernel/pid_max") as f:
        return int(f.read())


class TempDirCase(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="swarmtools-test-")
        self.tmp = Path(self._tmp.name)
        self.addCleanup(self._tmp.cleanup)

    def stand_in(self, ignore_term=False):
        """Start the stand-in; returns (popen, start). Waits until it is ready."""
        script = self.tmp / "swarm-agent"
        script.write_text(STAND_IN)
        popen, start = procs.spawn([sys.executable, str(script)]
                                   + (["--ignore-term"] if ignore_term else []),
                                   stdout=subprocess.PIPE)
        self.addCleanup(self._reap, popen)
        self.assertEqual(popen.stdout.readline().strip(), b"ready")
        return popen, start

    @staticmethod
    def _reap(popen):
        if popen.poll() is None:
            popen.kill()           # our own child, by its PID
        popen.wait(10)
        popen.stdout.close()


# ---------------------------------------------------------------------------- procfs

class StatTest(unittest.TestCase):
    def test_comm_with_spaces_and_parentheses(self):
        st = procfs.parse_stat(STAT_LINE)
        self.assertEqual(st.pid, 4242)
        self.assertEqual(st.comm, "swarm (agent) x)")
        self.assertEqual(st.state, "R")
        self.assertEqual(st.ppid, 17)
        self.assertEqual((st.utime, st.stime), (111, 22))
        self.assertEqual(st.threads, 9)
        self.assertEqual(st.starttime, 1234567)

    def test_short_or_garbled_line_is_refused(self):
        with self.assertRaises(ValueError):
            procfs.parse_stat("4242 (x) R 1 2 3\n")
        with self.assertRaises(ValueError):
            procfs.parse_stat("no parentheses here")

    def test_own_process(self):
        st = procfs.stat(os.getpid())
        self.assertIsNotNone(st)
        self.assertEqual(st.pid, os.getpid())
        self.assertEqual(st.ppid, os.getppid())
        self.assertIn(st.state, ("R", "S"))
        self.assertGreaterEqual(st.threads, 1)
        # Started after boot, and not in the future: uptime in ticks bounds it.
        with open("/proc/uptime") as f:
            uptime_ticks = float(f.read().split()[0]) * procfs.CLK_TCK
        self.assertGreater(st.starttime, 0)
        self.assertLessEqual(st.starttime, uptime_ticks + procfs.CLK_TCK)
        self.assertTrue(procfs.alive(os.getpid()))

    def test_no_such_process(self):
        gone = pid_max() + 1
        self.assertIsNone(procfs.stat(gone))
        self.assertFalse(procfs.alive(gone))
        self.assertEqual(procfs.cmdline(gone), [])
        self.assertIsNone(procfs.rss_mb(gone))
        self.assertIsNone(procfs.pss_uss_mb(gone))
        self.assertEqual(procfs.cpu_ns([gone]), {})

    def test_zombie_is_not_alive(self):
        child = subprocess.Popen(["true"])
        try:
            deadline = time.monotonic() + 10
            while procfs.stat(child.pid).state != "Z" and time.monotonic() < deadline:
                time.sleep(0.01)                 # exited, not reaped: a zombie
            self.assertEqual(procfs.stat(child.pid).state, "Z")
            self.assertFalse(procfs.alive(child.pid))
        finally:
            child.wait()


class CmdlineTest(unittest.TestCase):
    def test_parse(self):
        raw = b"/usr/bin/python3\0/repo/build/agent/swarm-agent\0--id\0\xff7\0"
        self.assertEqual(procfs.parse_cmdline(raw),
                         ["/usr/bin/python3", "/repo/build/agent/swarm-agent", "--id",
                          "\ufffd7"])
        self.assertEqual(procfs.parse_cmdline(b""), [])

    def test_child(self):
        child = subprocess.Popen(["sleep", "30"])
        try:
            deadline = time.monotonic() + 10     # until the exec is through
            while (procfs.cmdline(child.pid) != ["sleep", "30"]
                   and time.monotonic() < deadline):
                time.sleep(0.01)
            self.assertEqual(procfs.cmdline(child.pid), ["sleep", "30"])
        finally:
            child.kill()
            child.wait()


class MemoryTest(unittest.TestCase):
    def test_status_vmrss(self):
        self.assertEqual(procfs.parse_status_kb(STATUS, "VmRSS"), 10240)
        self.assertEqual(procfs.parse_status_kb(STATUS, "VmPeak"), 300000)
        self.assertIsNone(procfs.parse_status_kb(STATUS, "VmSwap"))
        with self.assertRaises(ValueError):
            procfs.parse_status_kb("VmRSS:\n", "VmRSS")

    def test_smaps_rollup(self):
        fields = procfs.parse_smaps_rollup(SMAPS_ROLLUP)
        self.assertEqual(fields["Rss"], 1752)
        self.assertEqual(fields["Shared_Clean"], 1584)
        self.assertNotIn("5653b0e2a000-7ffe51163000", fields)
        self.assertEqual(procfs.pss_uss_kb(fields), (509, 56 + 112))

    def test_own_process(self):
        rss = procfs.rss_mb(os.getpid())
        self.assertIsNotNone(rss)
        self.assertGreater(rss, 1.0)          # a Python interpreter: several MB
        self.assertLess(rss, 4096.0)
        pss, uss = procfs.pss_uss_mb(os.getpid())
        self.assertGreater(uss, 0.0)
        self.assertLessEqual(uss, pss + 1e-9)  # PSS = USS + a share of the shared pages
        self.assertLessEqual(pss, rss + 1.0)


class CpuTest(unittest.TestCase):
    def test_schedstat(self):
        self.assertEqual(procfs.parse_schedstat("306469 18969 2\n"), 306469)
        with self.assertRaises(ValueError):
            procfs.parse_schedstat("")

    def test_cpu_line(self):
        # user nice system idle iowait irq softirq steal
        busy, total = procfs.parse_cpu_line("cpu  100 5 50 1000 20 1 2 0 0 0\n")
        self.assertEqual(total, 1178)
        self.assertEqual(busy, 1178 - 1000 - 20)

    def test_own_cpu_counts_what_was_burned(self):
        pid = os.getpid()
        c0, p0 = procfs.cpu_ns([pid])[pid], time.process_time()
        while time.process_time() - p0 < 0.2:
            pass
        c1, p1 = procfs.cpu_ns([pid])[pid], time.process_time()
        burned_ns = (p1 - p0) * 1e9
        self.assertGreater(c1 - c0, 0.7 * burned_ns)
        self.assertLess(c1 - c0, 1.5 * burned_ns + 5e7)

    def test_host_ticks(self):
        busy, total = procfs.host_ticks()
        self.assertGreater(total, busy)
        self.assertGreater(busy, 0)


class HostTest(unittest.TestCase):
    def test_snmp_udp(self):
        udp = procfs.parse_snmp_udp(SNMP)
        self.assertEqual(udp["InDatagrams"], 132664384)   # not UdpLite's 7
        self.assertEqual(udp["RcvbufErrors"], 110831863)
        self.assertEqual(udp["OutDatagrams"], 100979415)
        self.assertEqual(len(udp), 9)
        with self.assertRaises(ValueError):
            procfs.parse_snmp_udp("Ip: Forwarding\nIp: 2\n")
        live = procfs.udp_counters()
        self.assertIn("InDatagrams", live)
        self.assertIn("RcvbufErrors", live)

    def test_port_range(self):
        self.assertEqual(procfs.parse_port_range("32768\t60999\n"), (32768, 60999))
        with self.assertRaises(ValueError):
            procfs.parse_port_range("32768\n")
        first, last = procfs.ephemeral_port_range()
        self.assertLess(0, first)
        self.assertLessEqual(first, last)
        self.assertLessEqual(last, 65535)

    def test_loadavg(self):
        self.assertEqual(procfs.parse_loadavg("0.52 0.48 0.40 2/345 6789\n"),
                         ["0.52", "0.48", "0.40"])
        live = procfs.loadavg()
        self.assertEqual(len(live), 3)
        for v in live:
            self.assertGreaterEqual(float(v), 0.0)


# ---------------------------------------------------------------------------- runs

def a_run(coordinator=None, leader=None, agents=None, target=None, starts=None):
    run = {"domain": 42, "pids": {"coordinator": coordinator, "leader": leader,
                                  "agents": agents or {}},
           "start_times": starts or {"coordinator": None, "leader": None, "agents": {}}}
    if target is not None:
        run["pids"]["target"] = target
    return run


class RunJsonTest(TempDirCase):
    def test_round_trip(self):
        run = a_run(coordinator=101, leader=103, agents={"1": 104, "2": 105},
                    starts={"coordinator": 11, "leader": 13, "agents": {"1": 14, "2": 15}})
        run["scenario"] = "/x/polygon30.yaml"
        runs.write_run(self.tmp, run)
        self.assertEqual(runs.read_run(self.tmp), run)
        self.assertEqual(runs.read_run(str(self.tmp)), run)     # a str path too
        self.assertEqual(sorted(p.name for p in self.tmp.iterdir()), ["run.json"])
        with open(self.tmp / "run.json") as f:
            self.assertEqual(json.load(f)["pids"]["agents"]["2"], 105)
        run["state"] = "running"                                # rewritten in place
        runs.write_run(self.tmp, run)
        self.assertEqual(runs.read_run(self.tmp)["state"], "running")

    def test_bad_run_dirs(self):
        with self.assertRaisesRegex(Fail, "not found: not a swarm run dir"):
            runs.read_run(self.tmp)
        (self.tmp / "run.json").write_text("{not json")
        with self.assertRaisesRegex(Fail, "cannot read"):
            runs.read_run(self.tmp)
        (self.tmp / "run.json").write_text('{"domain": 3}')
        with self.assertRaisesRegex(Fail, "no 'pids' object"):
            runs.read_run(self.tmp)

    def test_recorded_in_spawn_order(self):
        run = a_run(coordinator=101, leader=103, target=102,
                    agents={"10": 110, "2": 105, "1": 104},
                    starts={"coordinator": 11, "leader": 13, "target": 12,
                            "agents": {"1": 14, "2": "x"}})
        rec = runs.recorded(run)
        self.assertEqual([r.name for r in rec],
                         ["coordinator", "agent-1", "agent-2", "agent-10", "target", "leader"])
        self.assertEqual([r.pid for r in rec], [101, 104, 105, 110, 102, 103])
        self.assertEqual([r.start for r in rec], [11, 14, None, None, 12, 13])
        self.assertEqual(rec[1].binary, "swarm-agent")
        self.assertEqual(rec[4].binary, "swarm-target")
        self.assertEqual(runs.recorded_pids(run, ("agent",)), [104, 105, 110])
        self.assertEqual(runs.recorded_pids(run, ("coordinator", "leader")), [101, 103])
        # No pid yet (a run still starting): left out.
        self.assertEqual(runs.recorded_pids(a_run(coordinator=101)), [101])


class LivenessTest(TempDirCase):
    def test_own_process_by_pid_and_start_time(self):
        pid = os.getpid()
        start = procfs.stat(pid).starttime
        binary = os.path.basename(procfs.cmdline(pid)[0])
        self.assertTrue(runs.is_ours(pid, start, binary))
        self.assertFalse(runs.is_ours(pid, start + 1, binary))   # a recycled PID
        self.assertFalse(runs.is_ours(pid, start, "swarm-agent"))
        self.assertFalse(runs.is_ours(pid, None, binary))
        self.assertFalse(runs.is_ours(str(pid), start, binary))
        self.assertFalse(runs.is_ours(1, start, binary))          # never init
        self.assertFalse(runs.is_ours(pid_max() + 1, start, binary))
        # The launcher's own record of this process is not a live run: wrong binary.
        self.assertFalse(runs.run_is_live(a_run(coordinator=pid,
                                                starts={"coordinator": start})))

    def test_stand_in_run_is_live_until_stopped(self):
        popen, start = self.stand_in()
        self.assertEqual(start, procfs.stat(popen.pid).starttime)
        run = a_run(agents={"1": popen.pid}, starts={"agents": {"1": start}})
        self.assertTrue(runs.run_is_live(run))
        self.assertFalse(runs.run_is_live(a_run(agents={"1": popen.pid},
                                                starts={"agents": {"1": start - 1}})))
        (rec,) = runs.recorded(run)
        proc = procs.Proc.of_recorded(rec)        # as `swarm down` sees it: not a child
        self.assertTrue(proc.alive())
        self.assertEqual(procs.stop_group([proc], grace=10), 0)   # SIGTERM was enough
        self.assertTrue(proc.termed)
        self.assertFalse(proc.killed)
        self.assertFalse(proc.alive())
        self.assertFalse(runs.run_is_live(run))
        self.assertEqual(popen.wait(10), -signal.SIGTERM)
        self.assertFalse(proc.send(signal.SIGTERM))   # gone: nothing to signal

    def test_stand_in_ignoring_sigterm_is_killed(self):
        popen, start = self.stand_in(ignore_term=True)
        proc = procs.Proc("agent", "agent-1", "swarm-agent", popen.pid, start)
        t0 = time.monotonic()
        self.assertEqual(procs.stop_group([proc], grace=0.3), 1)
        self.assertGreaterEqual(time.monotonic() - t0, 0.3)
        self.assertTrue(proc.killed)
        self.assertEqual(popen.wait(10), -signal.SIGKILL)

    def test_hurry_skips_the_grace(self):
        popen, start = self.stand_in(ignore_term=True)
        proc = procs.Proc.of_child("agent", "agent-1", popen, start)
        self.assertEqual(proc.binary, os.path.basename(sys.executable))
        t0 = time.monotonic()
        self.assertEqual(procs.stop_group([proc], grace=30, hurry=lambda: True), 1)
        self.assertLess(time.monotonic() - t0, 5)
        self.assertEqual(proc.returncode, -signal.SIGKILL)

    def test_wrong_start_time_is_never_signalled(self):
        popen, start = self.stand_in()
        proc = procs.Proc("agent", "agent-1", "swarm-agent", popen.pid, start + 1)
        self.assertFalse(proc.send(signal.SIGTERM))
        self.assertEqual(procs.stop_group([proc], grace=0.1), 0)
        self.assertIsNone(popen.poll())               # untouched

    def test_live_domains(self):
        popen, start = self.stand_in()
        live, dead = self.tmp / "live", self.tmp / "dead"
        live.mkdir()
        dead.mkdir()
        (self.tmp / "broken").mkdir()
        (self.tmp / "broken" / "run.json").write_text("[1, 2")
        runs.write_run(live, dict(a_run(agents={"1": popen.pid},
                                        starts={"agents": {"1": start}}), domain=42))
        runs.write_run(dead, dict(a_run(agents={"1": popen.pid},
                                        starts={"agents": {"1": start + 1}}), domain=43))
        self.assertIsNone(runs.point_current(live, self.tmp))
        self.assertEqual(runs.live_domains(self.tmp), {42: live})


class RunDirTest(TempDirCase):
    def test_current(self):
        with self.assertRaisesRegex(Fail, "no current run"):
            runs.resolve_run_dir(None, self.tmp)
        run_dir = self.tmp / "polygon30-20250101-000000"
        run_dir.mkdir()
        self.assertIsNone(runs.point_current(run_dir, self.tmp))
        self.assertTrue((self.tmp / "current").is_symlink())
        self.assertEqual(runs.resolve_run_dir(None, self.tmp), run_dir.resolve())
        self.assertEqual(runs.resolve_run_dir(run_dir.name, self.tmp), run_dir.resolve())
        self.assertEqual(runs.resolve_run_dir(str(run_dir), self.tmp), run_dir.resolve())
        other = self.tmp / "other"
        other.mkdir()
        self.assertIsNone(runs.point_current(other, self.tmp))      # replaced
        self.assertEqual(runs.resolve_run_dir(None, self.tmp), other.resolve())
        with self.assertRaisesRegex(Fail, "does not exist"):
            runs.resolve_run_dir("no-such-run-dir-here", self.tmp)
        other.rmdir()
        with self.assertRaisesRegex(Fail, "which is not a directory"):
            runs.resolve_run_dir(None, self.tmp)

    def test_current_not_a_symlink_is_left_alone(self):
        (self.tmp / "current").mkdir()
        why = runs.point_current(self.tmp, self.tmp)
        self.assertIn("is not a symlink", why)
        self.assertFalse((self.tmp / "current").is_symlink())

    def test_new_run_dir(self):
        a = runs.new_run_dir("/config/polygon30.yaml", self.tmp)
        b = runs.new_run_dir(Path("/config/polygon30.yaml"), self.tmp)
        c = runs.new_run_dir("table1.yml", self.tmp)
        self.assertNotEqual(a, b)
        for d in (a, b, c):
            self.assertTrue(d.is_dir())
            self.assertEqual(d.parent, self.tmp.resolve())
        self.assertRegex(a.name, r"^polygon30-\d{8}-\d{6}$")
        self.assertRegex(b.name, r"^polygon30-\d{8}-\d{6}(-2)?$")
        self.assertRegex(c.name, r"^table1-\d{8}-\d{6}$")


class ActiveRunTest(TempDirCase):
    """Which run `swarm status` / `down` act on, and what they say with none running."""

    def write(self, name, run):
        d = self.tmp / name
        d.mkdir()
        runs.write_run(d, run)
        return d

    def test_active_run_and_observed_state(self):
        self.assertIsNone(runs.find_active_run(self.tmp / "missing"))
        self.assertIsNone(runs.find_active_run(self.tmp))
        popen, start = self.stand_in()
        dead = {"domain": 61, "state": "running",
                "pids": {"agents": {"1": pid_max() + 1}}, "start_times": {"agents": {"1": 1}}}
        old = self.write("old", dead)
        self.assertIsNone(runs.point_current(old, self.tmp))
        self.assertIsNone(runs.find_active_run(self.tmp))       # current is not live
        self.assertEqual(runs.observed_state(dead, {"agent-1": False}), "ended")
        live = dict(dead, pids={"agents": {"1": popen.pid}},
                    start_times={"agents": {"1": start}})
        new = self.write("new", live)
        self.assertEqual(runs.find_active_run(self.tmp), new.resolve())  # the newest live
        self.assertEqual(runs.observed_state(live, {"agent-1": True}), "ending")  # no coordinator
        self.assertEqual(runs.observed_state(dict(live, state="stopped"), {"agent-1": True}),
                         "stopped")

    def swarm(self, *args):
        env = dict(os.environ, SWARM_RUNS_DIR=str(self.tmp))
        return subprocess.run([sys.executable, str(paths.SWARM)] + list(args), env=env,
                              capture_output=True, text=True, timeout=60)

    def test_status_and_down_with_nothing_running_exit_0(self):
        for cmd in ("status", "down"):
            out = self.swarm(cmd)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertEqual(out.stdout, f"no swarm running in {self.tmp}\n")
        # A run that ended without its launcher (detached, then stopped): not "running".
        ended = self.write("ended", {"domain": 61, "state": "running",
                                     "pids": {"coordinator": pid_max() + 1},
                                     "start_times": {"coordinator": 1}})
        self.assertIsNone(runs.point_current(ended, self.tmp))
        out = self.swarm("status")
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(out.stdout, f"no swarm running in {self.tmp}\n"
                                     f"last run: {ended.resolve()} (state ended)\n")
        out = self.swarm("status", "--run-dir", str(ended))
        self.assertIn("state ended", out.stdout)
        self.assertNotIn("state running", out.stdout)


# ---------------------------------------------------------------------------- the rest

class DomainTest(unittest.TestCase):
    def test_parse_domain(self):
        self.assertEqual(domains.parse_domain("7", "--domain"), 7)
        self.assertEqual(domains.parse_domain(" 0 ", "--domain"), 0)
        self.assertEqual(domains.parse_domain(232, "SWARM_DOMAIN"), 232)
        with self.assertRaisesRegex(Fail, r"--domain = 233: must be in 0\.\.232"):
            domains.parse_domain("233", "--domain")
        with self.assertRaisesRegex(Fail, "SWARM_DOMAIN = 'x': must be an integer"):
            domains.parse_domain("x", "SWARM_DOMAIN")
        with self.assertRaises(Fail):
            domains.parse_domain("-1", "--domain")


class PathsTest(unittest.TestCase):
    def test_binaries(self):
        self.assertEqual(paths.bin_path("agent", "/b"), Path("/b/agent/swarm-agent"))
        self.assertEqual(paths.bin_path("target", "/b"), Path("/b/sim/swarm-target"))
        self.assertEqual(paths.bin_path("probe", "/b"), Path("/b/sim/swarm-dds-probe"))
        self.assertEqual(set(paths.bin_paths("/b")), set(paths.ROLES) | {"sim"})
        self.assertTrue((paths.REPO / "scripts" / "swarmtools" / "paths.py").is_file())
        self.assertTrue(paths.SWARM.is_file())


class StatusTest(TempDirCase):
    """status.query/wait_for against stand-in coordinators (shell scripts)."""

    def fake(self, name, body):
        exe = self.tmp / name
        exe.write_text("#!/bin/sh\n" + body + "\n")
        exe.chmod(exe.stat().st_mode | stat_mode.S_IXUSR)
        return exe

    def test_query(self):
        ok = self.fake("ok", 'echo "$1 $2 $3 $4" >&2; echo \'{"alive": 3, "leader": null}\'')
        self.assertEqual(status.query(ok, dict(os.environ)), {"alive": 3, "leader": None})
        self.assertIsNone(status.query(self.fake("fails", "exit 1"), dict(os.environ)))
        self.assertIsNone(status.query(self.fake("junk", "echo not json"), dict(os.environ)))

    def test_arguments(self):
        echo = self.fake("echo", 'printf \'{"argv": "%s"}\' "$*"')
        self.assertEqual(status.query(echo, None, timeout=2.5),
                         {"argv": "status --json --timeout 2.5"})

    def test_wait_for(self):
        # Counts its calls in a file: alive = 1, 2, 3, ...
        counter = self.tmp / "n"
        counter.write_text("0")
        exe = self.fake("count", f'n=$(($(cat {counter}) + 1)); echo $n > {counter}; '
                                 'echo "{\\"alive\\": $n}"')
        found, last = status.wait_for(exe, None, lambda s: s["alive"] >= 3, 20, poll_s=0.01)
        self.assertEqual(found, {"alive": 3})
        self.assertEqual(last, found)
        t0 = time.monotonic()
        found, last = status.wait_for(exe, None, lambda s: False, 0.3, poll_s=0.05)
        self.assertIsNone(found)
        self.assertGreater(last["alive"], 3)
        self.assertGreaterEqual(time.monotonic() - t0, 0.3)


class FaultsTest(TempDirCase):
    def test_chaos_plan_is_the_seeds_and_faults_do_not_overlap(self):
        a = faults.chaos_plan(7, 8, 10.0, 100.0, 4)
        self.assertEqual(a, faults.chaos_plan(7, 8, 10.0, 100.0, 4))
        self.assertNotEqual(a, faults.chaos_plan(8, 8, 10.0, 100.0, 4))
        ts = [f["t"] for f in a]
        self.assertEqual(ts, sorted(ts))
        for f in a:
            self.assertTrue(10.0 <= f["t"] < 100.0, f)
            if f["target"] == "agent":
                self.assertTrue(1 <= f["agent"] <= 8)
            else:
                self.assertTrue(1.0 <= f["for"] <= 3.0)
        self.assertEqual(faults.chaos_plan(1, 8, 10.0, 10.5, 3), [])

    def write(self, name, text):
        (self.tmp / name).write_text(text)

    def test_score_reads_detection_and_recovery_from_the_recording(self):
        self.write("faults.csv", "t_planned,t_done,action,target,agent,pid,for\n"
                                 "10,10.05,kill,agent,2,123,\n")
        self.write("events.csv", "t,event,agent,epoch,detail\n"
                                 "10.65,agent_lost,2,-1,silent\n10.66,replan,0,1,x\n")
        rows = ["t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode"]
        for k in range(0, 400):
            t = k * 0.05
            for a in (1, 2, 3):
                if a == 2 and t > 10.05:
                    continue    # killed
                err = 0.5 if 10.66 <= t < 13.0 else 1e-4
                rows.append(f"{t},{a},0,0,0,0,0,0,0,0,{err},fl")
        self.write("agents.csv", "\n".join(rows) + "\n")
        self.write("summary.json", json.dumps({"tolerance": 1e-3, "recording": {
            "missing_agent_steps": 0, "late_leader_samples": 0}}))
        s = faults.write_score(self.tmp)
        f = s["faults"][0]
        self.assertEqual(f["fault"], "kill agent 2")
        self.assertAlmostEqual(f["detect_s"], 0.6, places=6)
        self.assertAlmostEqual(f["recover_s"], 13.0 - 10.05, places=6)
        self.assertEqual(f["worst_pos_err_m"], 0.5)
        self.assertTrue(s["recording_complete"])
        self.assertIn("faults", json.loads((self.tmp / "summary.json").read_text()))
        self.assertIn("kill agent 2", faults.format_score(s))
        # No faults.csv: nothing to score.
        (self.tmp / "faults.csv").unlink()
        self.assertIsNone(faults.score(self.tmp))

    def test_a_coordinator_restart_is_scored_with_the_gap_it_left(self):
        self.write("faults.csv", "t_planned,t_done,action,target,agent,pid,for\n"
                                 "7,7.02,kill,coordinator,0,123,\n"
                                 "10,10.01,restart,coordinator,0,456,\n")
        self.write("events.csv", "t,event,agent,epoch,detail\n"
                                 "10.4,coordinator_restarted,0,1,x\n"
                                 "11.9,recording_resumed,0,-1,y\n")
        rows = ["t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode"]
        for k in range(0, 400):
            t = k * 0.05
            if not 6.2 < t < 11.9:
                rows.append(f"{t},1,0,0,0,0,0,0,0,0,1e-4,fl")
        self.write("agents.csv", "\n".join(rows) + "\n")
        self.write("summary.json", json.dumps({"tolerance": 1e-3, "recording": {
            "missing_agent_steps": 0, "gaps": [{"start": 6.2, "end": 11.9}]}}))
        s = faults.score(self.tmp)
        kill, restart = s["faults"]
        self.assertEqual(kill["fault"], "kill coordinator")
        self.assertIsNone(kill["detect_s"])      # nobody notices: the agents fly on
        self.assertEqual(restart["fault"], "restart coordinator")
        self.assertAlmostEqual(restart["detect_s"], 0.39, places=6)
        self.assertTrue(s["recording_complete"])
        self.assertEqual(s["recording_gaps"], [{"start": 6.2, "end": 11.9}])
        self.assertIn("not recorded from t = 6.20 s to 11.90 s (coordinator restarted)",
                      faults.format_score(s))


if __name__ == "__main__":
    unittest.main()
