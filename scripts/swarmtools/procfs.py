"""/proc, read once for the launcher, the benchmark and the tests.

Each `parse_*` takes a file's text (testable against fixtures) and raises ValueError on
text it cannot read; each reader opens the file and returns None (or {} / []) when the
process or the file is gone or unreadable, as a process may exit at any moment.
"""

import collections
import os

CLK_TCK = os.sysconf("SC_CLK_TCK")
DEAD_STATES = ("Z", "X", "x")   # zombie, dead: the PID is no running process

Stat = collections.namedtuple(
    "Stat", "pid comm state ppid utime stime threads starttime")
Stat.__doc__ = """/proc/PID/stat: comm without its parentheses; utime, stime and
starttime (since boot) in clock ticks (CLK_TCK per second)."""


def _read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


# ---------------------------------------------------------------------------- one process

def parse_stat(text):
    """A /proc/PID/stat line. comm (field 2) may hold spaces and parentheses, so the
    fields after it are those after the LAST ')'."""
    open_, close = text.index("("), text.rindex(")")
    rest = text[close + 2:].split()             # fields 3..
    try:
        return Stat(pid=int(text[:open_]), comm=text[open_ + 1:close], state=rest[0],
                    ppid=int(rest[1]), utime=int(rest[11]), stime=int(rest[12]),
                    threads=int(rest[17]), starttime=int(rest[19]))
    except IndexError:
        raise ValueError(f"short /proc stat line: {text[:80]!r}")


def stat(pid):
    """Stat of PID, or None if there is no such process (or its stat is unreadable)."""
    try:
        return parse_stat(_read(f"/proc/{pid}/stat", "rb").decode("ascii", "replace"))
    except (OSError, ValueError):
        return None


def alive(pid):
    """PID exists and is not a zombie (a process tearing down still counts)."""
    st = stat(pid)
    return st is not None and st.state not in DEAD_STATES


def parse_cmdline(raw):
    """/proc/PID/cmdline (bytes, NUL-separated) -> the argument list."""
    return [a.decode("utf-8", "replace") for a in raw.split(b"\0") if a]


def cmdline(pid):
    """PID's argument list; [] if it is gone, or a zombie (the kernel empties it)."""
    try:
        return parse_cmdline(_read(f"/proc/{pid}/cmdline", "rb"))
    except OSError:
        return []


def parse_status_kb(text, key):
    """The value in kB of `key` (e.g. "VmRSS") in /proc/PID/status text, or None."""
    for line in text.splitlines():
        if line.startswith(key + ":"):
            parts = line.split()
            if len(parts) < 2:
                raise ValueError(f"no value in {line!r}")
            return int(parts[1])
    return None


def rss_mb(pid):
    """VmRSS of PID in MB (2^20 bytes), or None."""
    try:
        kb = parse_status_kb(_read(f"/proc/{pid}/status"), "VmRSS")
    except (OSError, ValueError):
        return None
    return None if kb is None else kb / 1024.0


def parse_smaps_rollup(text):
    """/proc/PID/smaps_rollup -> {field: kB} (Rss, Pss, Private_Clean, ...)."""
    fields = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].endswith(":"):
            fields[parts[0][:-1]] = int(parts[1])
    return fields


def pss_uss_kb(fields):
    """(PSS, USS) in kB from parse_smaps_rollup's fields: USS = Private_Clean +
    Private_Dirty, what the process alone holds."""
    return fields["Pss"], fields["Private_Clean"] + fields["Private_Dirty"]


def pss_uss_mb(pid):
    """(PSS, USS) in MB from /proc/PID/smaps_rollup: RSS counts every shared-library page
    each process maps (libstdc++, libc, libcrypto, libddsc: ~7 MB, physically once);
    PSS shares them out, USS is what the process alone holds. None if unreadable."""
    try:
        pss, uss = pss_uss_kb(parse_smaps_rollup(_read(f"/proc/{pid}/smaps_rollup")))
    except (OSError, ValueError, KeyError):
        return None
    return pss / 1024.0, uss / 1024.0


def parse_schedstat(text):
    """/proc/PID[/task/TID]/schedstat -> ns spent on a CPU (its first field)."""
    fields = text.split()
    if not fields:
        raise ValueError("empty schedstat")
    return int(fields[0])


def cpu_ns(pids):
    """{pid: ns it has run on a CPU, all its threads} (the sum of
    /proc/PID/task/*/schedstat: ns resolution, unlike the 10 ms ticks of /proc/PID/stat,
    which cannot resolve 0.1 % of a core over 10 s; /proc/PID/schedstat alone would be
    the main thread only, missing Cyclone's receive and event threads). A process that
    is gone is left out."""
    out = {}
    for p in pids:
        total, seen = 0, False
        try:
            tasks = os.listdir(f"/proc/{p}/task")
        except OSError:
            continue
        for t in tasks:
            try:
                total += parse_schedstat(_read(f"/proc/{p}/task/{t}/schedstat"))
                seen = True
            except (OSError, ValueError):
                pass    # a thread that just ended
        if seen:
            out[p] = total
    return out


# ---------------------------------------------------------------------------- the host

def parse_cpu_line(line):
    """The first ("cpu ...") line of /proc/stat -> (busy, total) jiffies of all CPUs
    (idle = idle + iowait)."""
    v = [int(x) for x in line.split()[1:]]
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return sum(v) - idle, sum(v)


def host_ticks():
    """(busy, total) jiffies of all CPUs (/proc/stat): the whole host, as a cross-check."""
    with open("/proc/stat") as f:
        return parse_cpu_line(f.readline())


def parse_snmp_udp(text):
    """/proc/net/snmp -> {counter: value} of its two "Udp:" lines (names, then values;
    not UdpLite)."""
    rows = [line.split() for line in text.splitlines() if line.startswith("Udp:")]
    if len(rows) < 2:
        raise ValueError("no Udp: header and value lines")
    return dict(zip(rows[0][1:], (int(v) for v in rows[1][1:])))


def udp_counters():
    """The host's UDP counters (InDatagrams, RcvbufErrors, ...), or {}."""
    try:
        return parse_snmp_udp(_read("/proc/net/snmp"))
    except (OSError, ValueError):
        return {}


def parse_port_range(text):
    """/proc/sys/net/ipv4/ip_local_port_range -> (first, last)."""
    first, last = (int(v) for v in text.split())
    return first, last


def ephemeral_port_range():
    """The kernel's ephemeral (local) port range, (first, last)."""
    return parse_port_range(_read("/proc/sys/net/ipv4/ip_local_port_range"))


def parse_loadavg(text):
    """/proc/loadavg -> its 1, 5 and 15 min load averages as the strings it holds."""
    return text.split()[:3]


def loadavg():
    return parse_loadavg(_read("/proc/loadavg"))
