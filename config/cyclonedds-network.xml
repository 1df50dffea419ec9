<?xml version="1.0" encoding="UTF-8"?>
<!--
  dtgrasp Cyclone DDS 0.10.2 configuration for real networks: services and workers on
  several hosts. Nothing is hard-wired: two environment variables, which Cyclone
  expands in the values of this file (${NAME}, ${NAME:-default}, ${NAME:?message}),
  give each process its interface and its peers:

    DTGRASP_DDS_INTERFACE  the one network interface to use, by name (e.g. eno1)
    DTGRASP_DDS_PEERS      the peers, comma-separated: host names or IPv4 addresses
                           of every host that runs dtgrasp processes, this one
                           included when it runs more than one (e.g.
                           "planner1,10.0.0.12,10.0.0.13")

    CYCLONEDDS_URI=file://<prefix>/share/dtgrasp/config/cyclonedds-network.xml \
    DTGRASP_DDS_INTERFACE=eno1 DTGRASP_DDS_PEERS=planner1,worker1,worker2 \
      dtgrasp-sim-worker

  Either unset: the process refuses to start (${NAME:?...}), it never falls back on
  Cyclone's defaults (every interface, multicast). Or copy this file and write the
  values in. The facts behind each setting: docs/dds.md §6 (and §1-4).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- Only the named interface: the network the dtgrasp hosts share, never the
             others a host may have. multicast="false": never multicast on it. -->
        <NetworkInterface name="${DTGRASP_DDS_INTERFACE:?set DTGRASP_DDS_INTERFACE to the network interface dtgrasp uses}" multicast="false"/>
      </Interfaces>
      <!-- Multicast is not assumed anywhere (switches, VPNs and clouds often drop
           it): discovery and data are unicast. -->
      <AllowMulticast>false</AllowMulticast>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
      <!-- MaxMessageSize and FragmentSize stay at Cyclone's defaults (14720 B, 1344 B):
           datagrams that fit an Ethernet frame, so a lost IP fragment on a real
           network does not lose a 64 kB datagram (the loopback and compose
           configurations use larger ones). -->
    </General>
    <Discovery>
      <!-- Unicast discovery needs a participant index per process (0.10's default
           "none" makes it impossible); peers probe the ports of indices
           0..MaxAutoParticipantIndex on every peer address. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Processes per host: room for 24 workers on one host plus the services and
           clients. 0.10.2 allows N processes per host with N here (not N + 1). Each
           announcement goes to (peers x N) ports, so do not make it much larger than
           needed. -->
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <!-- One comma-separated list. Host names are resolved once, when a process
             starts (first address only), and a name that does not resolve then drops
             itself and the names after it: list addresses, or names that always
             resolve. A process also finds every process that announces itself to it,
             so it is enough that, of any two hosts, one lists the other. -->
        <Peer Address="${DTGRASP_DDS_PEERS:?set DTGRASP_DDS_PEERS to the dtgrasp hosts, comma-separated}"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- Ask for 4 MB of socket receive buffer but accept what net.core.rmem_max
           gives (with only max set, 0.10.2 does not fail when it gets less). -->
      <SocketReceiveBufferSize max="4MB"/>
      <Watermarks>
        <WhcHigh>32MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
