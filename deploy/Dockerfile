# swarmtrack image: Debian 12, every dependency through deploy/install-deps.sh, the project built
# and installed to /usr/local (binaries in /usr/local/bin, scenarios in /usr/local/share/swarmtrack).
# Build from the repository root:
#   docker build -f deploy/Dockerfile -t swarmtrack:latest .     (or: podman build ...)
# Then a swarm: swarmtrack compose --vehicles 5 scenarios/paper/tracking-eight.toml > swarm.yml;
# docker-compose -f swarm.yml up   (README, "Every vehicle its own host").
FROM debian:12
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /tmp/build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSWARMTRACK_BUILD_TESTS=OFF \
      -DSWARMTRACK_BUILD_BENCHMARKS=OFF \
 && cmake --build /tmp/build -j "$(nproc)" \
 && cmake --install /tmp/build \
 && rm -rf /tmp/build
# Logs, commands.sh and results of every host: the compose file mounts the volume `run` here.
VOLUME /var/lib/swarmtrack/run
ENTRYPOINT []
CMD ["swarmtrack", "--help"]
