# dtgrasp image: the CLI (dtgrasp) and the four DDS services (dtgrasp-decomposer,
# dtgrasp-candidates, dtgrasp-sim-worker, dtgrasp-ranker) in /opt/dtgrasp, run as a
# non-root user. Built from the repository root:
#
#   docker build -f docker/Dockerfile -t dtgrasp .     (compose.yaml does the same)
#
# Stage 1 builds with the same scripts as a developer machine; stage 2 holds only the
# installed tree and the runtime shared libraries it links (checked with ldd below).

# Stage "toolchain": every Debian package the project builds with (apt-get) and ODE with
# thread-local collision caches (scripts/build-ode, into /src/.deps/ode; the build
# context leaves a host's .deps out), a stage of its own that only a change of these two
# scripts rebuilds (a source change rebuilds from stage "build" on); scripts/test-compose
# tags it to keep it as the cache.
FROM debian:bookworm AS toolchain
WORKDIR /src
COPY scripts/bootstrap scripts/build-ode scripts/
RUN scripts/bootstrap

FROM toolchain AS build
# Marks the build stage's images, which nothing needs once the runtime stage has its
# files (scripts/test-compose prunes them by this label).
LABEL org.dtgrasp.stage=build
COPY . .
# The normal Release build without the test suite, installed into /opt/dtgrasp: bin/ (the
# five binaries), share/dtgrasp/hands, share/dtgrasp/config, share/doc/dtgrasp.
RUN DTGRASP_BUILD_DIR=/src/build DTGRASP_CMAKE_ARGS="-DDTGRASP_BUILD_TESTS=OFF" scripts/build \
 && cmake --install /src/build --prefix /opt/dtgrasp

FROM debian:bookworm
# The shared libraries the binaries need (readelf -d NEEDED -> dpkg -S), no -dev
# package; apt-get pulls in what these need in turn. libc6, libgcc-s1 and libstdc++6
# are in the base image already and listed for completeness. ODE is linked statically
# (scripts/build-ode), so no libode.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libc6 \
      libgcc-s1 \
      libstdc++6 \
      libddsc0debian \
      libassimp5 \
      libprotobuf32 \
      libqhull-r8.0 \
      liburdfdom-model3.0 \
      libconsole-bridge1.0 \
      libyaml-cpp0.7 \
      liboctomap1.9 \
      libnlopt0 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/dtgrasp /opt/dtgrasp
# Fail the image build, not a container later, when a library is missing.
RUN for b in /opt/dtgrasp/bin/*; do \
      if ldd "$b" | grep -F "not found"; then echo "missing libraries for $b" >&2; exit 1; fi; \
    done
# A non-root user; /results (the ranker's archives) and /cache (the decomposer's cache)
# are its own, so named volumes mounted there start out writable by it.
RUN useradd --system --create-home --home-dir /home/dtgrasp --shell /usr/sbin/nologin dtgrasp \
 && mkdir -p /results /cache \
 && chown dtgrasp:dtgrasp /results /cache
USER dtgrasp
WORKDIR /home/dtgrasp
ENV PATH=/opt/dtgrasp/bin:$PATH
# Without CYCLONEDDS_URI every dtgrasp process uses the installed loopback-only
# configuration (share/dtgrasp/config/cyclonedds-local.xml); compose.yaml sets it to the
# compose network's configuration.
CMD ["dtgrasp", "--help"]
