"""A run's status as the coordinator reports it: `swarm-coordinator status --json`, run in
the run's domain (SWARM_DOMAIN, SWARM_DISCOVERY in `env`)."""

import json
import subprocess
import time

EXTRA_S = 15.0      # beyond the CLI's own --timeout, before the call is given up


def query(coordinator, env, timeout=5.0):
    """The status as a dict, or None if the coordinator did not answer within `timeout`
    s (the CLI's --timeout), the CLI failed, hung or printed no JSON."""
    try:
        r = subprocess.run([str(coordinator), "status", "--json", "--timeout", f"{timeout:g}"],
                           env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                           timeout=timeout + EXTRA_S)
    except subprocess.TimeoutExpired:
        return None
    if r.returncode != 0:
        return None
    try:
        return json.loads(r.stdout)
    except ValueError:
        return None


def wait_for(coordinator, env, predicate, timeout, poll_s=0.2, query_timeout=5.0):
    """Poll query() until predicate(status) holds or `timeout` s have passed.
    Returns (the status that satisfied it or None, the last status received or None)."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        st = query(coordinator, env, query_timeout)
        if st is not None:
            last = st
            if predicate(st):
                return st, last
        time.sleep(poll_s)
    return None, last
