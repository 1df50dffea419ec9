# dtgrasp as a distributed system on one host: one container per process, all from the
# image docker/Dockerfile builds, talking Cyclone DDS over the compose network "dds"
# with config/cyclonedds-compose.xml (unicast discovery, no multicast).
#
#   docker compose up -d                          # services and 2 sim workers
#   docker compose up -d --scale sim-worker=4     # 4 sim workers
#   docker compose run --rm client                # the live monitor (Ctrl-C leaves it)
#   docker compose run --rm client dtgrasp workers
#   docker compose down                           # stop; add -v to drop the volumes
#
# Podman (podman-compose 1.0.3, Debian 12), as scripts/test-compose runs it: it ignores
# `profiles` and `--scale`, so name the services and set the replicas instead:
#
#   DTGRASP_SIM_WORKERS=4 podman-compose up -d decomposer candidates ranker sim-worker
#
# Run for real with podman by scripts/test-compose (tests/compose/README.md); checked
# statically by tests/deploy/compose_test.cpp.
name: dtgrasp

# The Cyclone configuration, read-only, where CYCLONEDDS_URI points.
x-dds-config: &dds-config
  type: bind
  source: ./config/cyclonedds-compose.xml
  target: /etc/dtgrasp/cyclonedds.xml
  read_only: true

x-dtgrasp: &dtgrasp
  image: dtgrasp:latest
  build:
    context: .
    dockerfile: docker/Dockerfile
  # A service that exits with an error (a crash) comes back; `docker compose stop`
  # stays stopped.
  restart: unless-stopped
  environment:
    CYCLONEDDS_URI: file:///etc/dtgrasp/cyclonedds.xml
  volumes:
    - *dds-config
  networks:
    - dds

services:
  # Discovery (config/cyclonedds-compose.xml): every process has decomposer, candidates
  # and ranker as its unicast peers, by name. Each of these starts after the ones before
  # it (depends_on), so it finds them by name and they find it through its announcements;
  # one restarted by its restart policy announces itself again from wherever it comes
  # back, so no fixed addresses are needed.
  decomposer:
    <<: *dtgrasp
    command: ["dtgrasp-decomposer", "--cache", "/cache"]
    volumes:
      - *dds-config
      - cache:/cache

  candidates:
    <<: *dtgrasp
    command: ["dtgrasp-candidates"]
    depends_on: [decomposer]

  ranker:
    <<: *dtgrasp
    command: ["dtgrasp-ranker", "--results", "/results"]
    depends_on: [candidates]
    volumes:
      - *dds-config
      - results:/results

  # Scaled: no container_name, no ports, no fixed address. Each replica's worker id is
  # its default, <container host name>-<pid>, unique per container. The workers announce
  # themselves to the three services; they need not find each other.
  sim-worker:
    <<: *dtgrasp
    command: ["dtgrasp-sim-worker", "--slots", "2"]
    depends_on: [decomposer, candidates, ranker]
    deploy:
      replicas: ${DTGRASP_SIM_WORKERS:-2}

  # The CLI, on demand: docker compose run --rm client [dtgrasp SUBCOMMAND ...]
  # (default: the live monitor). To see the workers too (monitor, workers), it adds the
  # address of every sim-worker replica as a peer when it starts
  # (DTGRASP_DDS_PEER_HOSTS): Cyclone itself would resolve the one name to one replica.
  client:
    <<: *dtgrasp
    profiles: [client]
    restart: "no"
    command: ["dtgrasp", "monitor"]
    depends_on: [decomposer, candidates, ranker]
    environment:
      CYCLONEDDS_URI: file:///etc/dtgrasp/cyclonedds.xml
      DTGRASP_DDS_PEER_HOSTS: sim-worker

networks:
  dds: {}

volumes:
  # The ranker's archives (<job>/grasps.json, grasps.pb) and the decomposer's cache.
  results:
  cache:
