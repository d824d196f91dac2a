<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10 loopback configuration with all-to-all (multicast) discovery, for tools
  (ddsperf) and the in-process DDS tests (tests/dds_test.cpp), selected through
  CYCLONEDDS_URI=file://<this file> (tests/dds_test.cpp sets that when it is unset, because
  without a config Cyclone ranks eth0 above lo and would use it).

  The swarm's own processes do not read this file: each generates its config from
  (domain, discovery, role) in idl/discovery.cpp (star discovery by default; `--discovery
  mesh` is the equivalent of this file). The notes below are the measurements that led
  to these mesh settings.

  The domain id is not fixed here (id="any"): each process passes its own, from
  SWARM_DOMAIN (0..232), so concurrent runs and tests stay apart.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <!-- lo only, with multicast forced on: Linux's lo lacks the MULTICAST flag, so
           Cyclone would otherwise disable multicast and fall back to unicast discovery
           over participant-index ports, where the 10th process fails in
           dds_create_participant ("Failed to find a free participant index") and the
           index ceiling is 120 per domain. With multicast there is no such limit
           (122 participants measured) and discovery of N = 100 is faster. -->
      <Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces>
      <!-- Multicast for discovery and data. Measured here (2 cores): with data unicast
           (AllowMulticast spdp) discovery becomes N^2 unicast SEDP and 100 processes
           never finished matching within 60 s; with multicast they match in tens of
           seconds. The price of data multicast: a topic read in two or more processes
           goes to every process of the domain. AgentState is therefore read only by the
           coordinator in realtime runs (the lockstep leader also reads it, for pacing:
           at N = 50 that cost 129 % of a core against 34 % without). -->
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <!-- Ports are ephemeral with multicast discovery: no participant index needed. -->
      <ParticipantIndex>none</ParticipantIndex>
      <!-- Idle CPU at 100 processes is dominated by SPDP (participant announcement)
           resends: every resend is received by every process. Cyclone resends at
           min(SPDPInterval, 0.8 x LeaseDuration), 8 s by default (10 s lease).
           Measured on 2 cores, N = 100 agents + leader + coordinator (% of one core,
           all processes together, after discovery settled):
                                         no data   10 Hz star (leader -> agents,
                                                   agents -> coordinator)
             default (10 s, 8 s):          47%       79%
             30 s lease, 24 s interval:   9-13%     35-41%
           N = 120 with these settings: all matched in 15 s, 47% at 10 Hz. Discovery of
           a new process is not slowed: it announces itself at once and peers answer it
           directly. (The liveliness kind matters far more than this: automatic 1 s
           liveliness on every agent's writer took 195-200% either way, which is why
           AgentState uses manual-by-topic liveliness; see idl/dds.h.)
           What a longer lease costs: a killed process's participant (and its readers)
           lingers for up to 30 s. Failure detection does not rely on it: every
           swarmform writer carries a 1 s liveliness lease (idl/dds.h), and the writers'
           keep-last histories mean a lingering dead reader never blocks a writer. -->
      <LeaseDuration>30 s</LeaseDuration>
      <SPDPInterval>24 s</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
