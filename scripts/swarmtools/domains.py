"""DDS domain numbers. The port arithmetic (which domains collide with the kernel's
ephemeral ports, per discovery mode) belongs to the binaries: `swarm-coordinator
dds-config ROLE --domain D --discovery M` prints the role's Cyclone config or refuses the
domain (exit 2) with the reason."""

import subprocess

from .errors import Fail

DOMAIN_MAX = 232
DDS_CONFIG_TIMEOUT_S = 30


def parse_domain(text, what):
    """`text` as a domain 0..DOMAIN_MAX; Fail naming `what` (an option or variable)."""
    try:
        d = int(str(text).strip())
    except ValueError:
        raise Fail(f"{what} = {text!r}: must be an integer 0..{DOMAIN_MAX}")
    if not 0 <= d <= DOMAIN_MAX:
        raise Fail(f"{what} = {d}: must be in 0..{DOMAIN_MAX}")
    return d


def dds_config(coordinator, role, domain, discovery, timeout=DDS_CONFIG_TIMEOUT_S):
    """`swarm-coordinator dds-config ROLE` as a CompletedProcess (text)."""
    cmd = [str(coordinator), "dds-config", role, "--domain", str(domain),
           "--discovery", discovery]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def check_domain(coordinator, domain, discovery):
    """None if `domain` can be used with `discovery` on this host, else why not."""
    try:
        out = dds_config(coordinator, "coordinator", domain, discovery)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise Fail(f"cannot run {coordinator} dds-config: {e}", code=2)
    if out.returncode == 0:
        return None
    msg = out.stderr.strip()
    return msg.split(": ", 1)[1] if msg.startswith("swarm-coordinator dds-config: ") else msg
