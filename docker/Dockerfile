# glean-server and glean-sim images. Build from the repository root:
#   docker build -f docker/Dockerfile --target glean-server -t glean-server .
#   docker build -f docker/Dockerfile --target glean-sim -t glean-sim .
# or run everything with docker/compose.yaml.

# The build stage installs exactly what the README's setup installs, and builds the three
# binaries only: no tests, no benchmarks.
FROM debian:12 AS build
WORKDIR /src
COPY scripts/setup.sh scripts/setup.sh
RUN bash scripts/setup.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# Portable code (no -march=native): the image may run on another CPU than the one that built it.
RUN cmake -S . -B build -G Ninja -DGLEAN_NATIVE=OFF -DGLEAN_BUILD_TESTS=OFF \
      -DGLEAN_BUILD_BENCHMARKS=OFF \
 && cmake --build build --target glean-server glean-sim glean

# Only the shared libraries the binaries link: no compiler, no headers, no test tools.
FROM debian:12-slim AS runtime
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libabsl20220623 libc-ares2 libcivetweb1 libgrpc++1.51 libgrpc29 libode8 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libprotobuf32 libre2-9 libssl3 \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 glean \
 && useradd --system --uid 10001 --gid 10001 --no-create-home glean
COPY --from=build /src/build/bin/glean-server /src/build/bin/glean-sim /src/build/bin/glean \
     /usr/local/bin/
# Numeric, so that Kubernetes' runAsNonRoot can verify it without reading /etc/passwd.
USER 10001:10001

FROM runtime AS glean-server
# The models are not in the image: mount a repository here (compose mounts ../model_repository
# read-only; Kubernetes a volume). The server polls it for new versions.
VOLUME /srv/glean/model_repository
EXPOSE 50051 9464
# SIGTERM drains running plans (up to --drain_timeout) and exits 0.
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=15s --timeout=6s --start-period=30s --retries=3 \
  CMD ["glean", "health", "127.0.0.1:50051", "--service", "glean.v1.Planner", "--timeout", "5s"]
ENTRYPOINT ["glean-server", "--model_repository=/srv/glean/model_repository", "--port=50051", \
            "--metrics_address=0.0.0.0:9464"]

FROM runtime AS glean-sim
EXPOSE 50052 9465
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=15s --timeout=6s --start-period=10s --retries=3 \
  CMD ["glean", "health", "127.0.0.1:50052", "--service", "glean.v1.Simulator", "--timeout", "5s"]
ENTRYPOINT ["glean-sim", "serve", "--port=50052", "--metrics_address=0.0.0.0:9465"]
