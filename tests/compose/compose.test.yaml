# scripts/test-compose's override of compose.yaml: the network made internal (nothing
# leaves the machine: a subnet route only, no gateway) and a client to run the CLI in.
# Nothing else differs from what a user runs.
networks:
  dds:
    internal: true

services:
  # Stays up so that the test runs each CLI command in it with `podman exec`; its
  # /data is the test's directory on the host (meshes in, results out).
  test-client:
    image: dtgrasp:latest
    restart: "no"
    command: ["sleep", "infinity"]
    depends_on: [decomposer, candidates, ranker, sim-worker]
    environment:
      CYCLONEDDS_URI: file:///etc/dtgrasp/cyclonedds.xml
      DTGRASP_DDS_PEER_HOSTS: sim-worker
    volumes:
      - type: bind
        source: ./config/cyclonedds-compose.xml
        target: /etc/dtgrasp/cyclonedds.xml
        read_only: true
      - type: bind
        source: ${DTGRASP_TEST_DATA:?set by scripts/test-compose}
        target: /data
    networks:
      - dds
