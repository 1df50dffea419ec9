<?xml version="1.0" encoding="UTF-8"?>
<!--
  dtgrasp loopback-only Cyclone DDS 0.10.2 configuration, for tests and local runs.
  Used through CYCLONEDDS_URI=file://<repo>/config/cyclonedds-local.xml, which
  scripts/with-loopback-dds sets. Nothing sent with it leaves the machine: the only
  interface is lo, multicast is off everywhere, discovery is unicast to 127.0.0.1.
  (Receive sockets still bind 0.0.0.0, as Cyclone always does; run inside a private
  network namespace - with-loopback-dds does, as root - to rule out even that.)
  The reason for each setting: docs/dds.md.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
      <!-- Large samples (meshes of several MB): fewer, larger datagrams. Took 5 MB
           samples from ~71 MB/s to ~258 MB/s on loopback. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <!-- Without multicast, unicast discovery needs a participant index per process
           (0.10's default "none" makes it impossible): each process takes a free one and
           peers probe the ports of indices 0..MaxAutoParticipantIndex on 127.0.0.1. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- 0.10.2 off-by-one: N allows N processes per host and domain, not N + 1.
           64 leaves room for 32 workers plus services, CLI and tests. Past it,
           dds_create_participant fails ("Failed to find a free participant index"). -->
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- Room for a multi-MB sample's fragments in the socket and the writer's history
           cache. Asks for 4 MB and accepts what net.core.rmem_max allows (a stock Debian
           allows about 208 KB): with only max set, Cyclone 0.10.2 does not fail when it
           gets less, where a min would make every participant fail to start. -->
      <SocketReceiveBufferSize max="4MB"/>
      <Watermarks>
        <WhcHigh>32MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
