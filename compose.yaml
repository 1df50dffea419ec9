# dtgrasp as a distributed system on one host: one container per process, all from the
# image docker/Dockerfile builds, talking Cyclone DDS over the compose network "dds"
# with config/cyclonedds-compose.xml (unicast discovery to the service names, no
# multicast).
#
#   docker compose up -d                          # services and 2 sim workers
#   docker compose up -d --scale sim-worker=4     # 4 sim workers
#   docker compose run --rm client dtgrasp --help # the CLI on the same DDS network
#
# Not yet run on the machine it was written on (no container engine there); tests/deploy
# checks it statically: every command's binary and options exist, every mounted file is
# in the repository, CYCLONEDDS_URI names the mounted configuration, sim-worker scales.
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

services:
  # The three services have fixed addresses: Cyclone resolves the peer names once, when
  # a process starts, so a service restarted by its restart policy must come back at the
  # address the others resolved. Each starts after the ones before it (depends_on), so
  # it finds them by name and they find it through its announcements.
  decomposer:
    <<: *dtgrasp
    command: ["dtgrasp-decomposer", "--cache", "/cache"]
    volumes:
      - *dds-config
      - cache:/cache
    networks:
      dds:
        ipv4_address: 10.213.80.10

  candidates:
    <<: *dtgrasp
    command: ["dtgrasp-candidates"]
    depends_on: [decomposer]
    networks:
      dds:
        ipv4_address: 10.213.80.11

  ranker:
    <<: *dtgrasp
    command: ["dtgrasp-ranker", "--results", "/results"]
    depends_on: [candidates]
    volumes:
      - *dds-config
      - results:/results
    networks:
      dds:
        ipv4_address: 10.213.80.12

  # Scaled: no container_name, no ports, no fixed address. Each replica's worker id is
  # its default, <container host name>-<pid>, unique per container.
  sim-worker:
    <<: *dtgrasp
    command: ["dtgrasp-sim-worker", "--slots", "2"]
    depends_on: [decomposer, candidates, ranker]
    deploy:
      replicas: 2
    networks:
      - dds

  # The CLI, on demand: docker compose run --rm client dtgrasp SUBCOMMAND ...
  # It shares the candidates container's network (and address), to which every worker
  # announces itself, so it finds the scaled workers too (DDS readers of its job
  # requests); a name for each replica would resolve to one of them only.
  client:
    <<: *dtgrasp
    profiles: [client]
    restart: "no"
    command: ["dtgrasp", "monitor"]
    depends_on: [candidates]
    network_mode: "service:candidates"

networks:
  dds:
    ipam:
      config:
        # A private /24 for the services' fixed addresses; the workers take theirs from
        # the upper half. Change the subnet and the three addresses together if it
        # collides with a network of the host.
        - subnet: 10.213.80.0/24
          ip_range: 10.213.80.128/25

volumes:
  # The ranker's archives (<job>/grasps.json, grasps.pb) and the decomposer's cache.
  results:
  cache:
