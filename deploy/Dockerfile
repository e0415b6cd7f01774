# swarmtrack image: Debian 12, every dependency through deploy/install-deps.sh, the project built
# and installed to /usr/local (binaries in /usr/local/bin, scenarios in /usr/local/share/swarmtrack).
# Build from the repository root:
#   docker build -f deploy/Dockerfile -t swarmtrack:latest .     (or: podman build ...)
# Then a swarm: swarmtrack compose --vehicles 5 scenarios/paper/tracking-eight.toml > swarm.yml;
# docker-compose -f swarm.yml up   (README, "Every vehicle its own host"); under Podman (podman-compose
# 1.0.3 cannot set the services' addresses): deploy/podman-swarm.sh, which builds this image too.
FROM debian:12
COPY deploy/install-deps.sh /tmp/install-deps.sh
# --image: what building and running needs (no linters, Node, test frameworks; no npm registry).
RUN /tmp/install-deps.sh --image && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY . /src
# The build flags are the project's development build (an -O2 release build without debug info) and
# the build directory sits in the source tree, so that a compiler cache shared with a development
# checkout hits: `podman build -v CCACHE_DIR:/root/.cache/ccache` (deploy/podman-swarm.sh does this;
# the paths are made relative to /src). Without a cache mounted ccache only costs a little.
ARG CCACHE_BASEDIR=/src
ARG CCACHE_NOHASHDIR=1
RUN cmake -S /src -B /src/build-image -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -DNDEBUG" -DSWARMTRACK_WERROR=ON \
      -DSWARMTRACK_BUILD_TESTS=OFF -DSWARMTRACK_BUILD_BENCHMARKS=OFF \
 && cmake --build /src/build-image -j "$(nproc)" \
 && cmake --install /src/build-image \
 && rm -rf /src/build-image
# Logs, commands.sh and results of every host: the compose file mounts the volume `run` here.
VOLUME /var/lib/swarmtrack/run
ENTRYPOINT []
CMD ["swarmtrack", "--help"]
