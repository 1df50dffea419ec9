<?xml version="1.0" encoding="UTF-8"?>
<!--
  dtgrasp Cyclone DDS 0.10.2 configuration for compose.yaml (docker compose / podman
  compose): every service runs in a container of its own on the compose network "dds".
  compose.yaml mounts this file read-only and points CYCLONEDDS_URI at it.
  Multicast is never assumed; discovery is unicast to the compose service names.
  The facts behind each setting: docs/dds.md §6 (and §1-4).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- The container's own interface on the compose network: eth0 in a Docker or
             Podman container (lo is not used: the peers are other containers).
             Cyclone expands ${VAR:-default} in values, so DTGRASP_DDS_INTERFACE names
             another one when a runtime names it differently. multicast="false": the
             interface is not asked to multicast even if it says it can. -->
        <NetworkInterface name="${DTGRASP_DDS_INTERFACE:-eth0}" multicast="false"/>
      </Interfaces>
      <!-- No multicast at all (SPDP, data, retransmits): bridges and overlay networks
           do not all carry it, and unicast discovery below does not need it. -->
      <AllowMulticast>false</AllowMulticast>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
      <!-- Large samples (meshes of several MB) in fewer, larger datagrams, as on
           loopback: the compose network is one host's bridge, where IP fragments are
           not lost on the way. -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <!-- Unicast discovery needs a participant index per process (0.10's default
           "none" makes it impossible): each process takes the first free index on its
           own address, and peers probe the ports of indices 0..MaxAutoParticipantIndex
           on every peer address. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Each container has an address of its own, so the index counts the processes
           in ONE container, not the workers: one per service, plus the clients that
           share the candidates container's network (compose.yaml's client service) or
           are started in a container with `docker compose exec`. 0.10.2 allows N
           processes per address with N here (off by one: not N + 1). -->
      <MaxAutoParticipantIndex>8</MaxAutoParticipantIndex>
      <Peers>
        <!-- The compose service names; Cyclone resolves host names in Peer addresses,
             once, when a process starts, and takes the first address only. So:
             - one name per Peer element: a name that does not resolve (a service not
               started yet) is skipped with an error, and would drop the names after
               it in a comma-separated list;
             - compose.yaml starts decomposer, candidates, ranker, then the workers,
               each after the ones before it, so every process finds those started
               before it and they find it through its announcements (Cyclone adds a
               participant it hears from to the addresses it announces itself to);
               a service restarted at another address announces itself again, so the
               others find it there;
             - the scaled sim-worker replicas share one name, which would resolve to
               one of them only: they are not peers here, they announce themselves to
               the three services. A client that must see them (dtgrasp monitor,
               workers) sets DTGRASP_DDS_PEER_HOSTS=sim-worker: dtgrasp then resolves
               the name to every replica's address and adds each as a peer. -->
        <Peer Address="decomposer"/>
        <Peer Address="candidates"/>
        <Peer Address="ranker"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- Ask for 4 MB of socket receive buffer (room for a multi-MB sample's
           fragments) but accept what the host's net.core.rmem_max gives: with only
           max set, Cyclone 0.10.2 does not fail when it gets less (a min would). -->
      <SocketReceiveBufferSize max="4MB"/>
      <Watermarks>
        <WhcHigh>32MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
