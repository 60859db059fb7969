# ogskel container image: ogskel-server (the gRPC service) and the ogskel CLI.
#   docker build -t ogskel:0.1.0 .
#   docker run --rm -p 50051:50051 -p 127.0.0.1:9090:9090 ogskel:0.1.0
# Configuration is by OGSKEL_<FLAG> environment variables (ogskel-server --help).
# deploy/README.md has compose and Kubernetes.

# Build stage: the README's own set-up and build (scripts/quickstart.sh build:
# Debian packages, CMake + Ninja, Release, -Werror), without tests and benchmarks,
# then the CMake install rules into /opt/ogskel.
FROM debian:12 AS build
WORKDIR /src
COPY . .
# The ccache cache mount keeps rebuilds after a source change incremental
# (BuildKit; quickstart.sh installs ccache and CMake uses it when present).
RUN --mount=type=cache,target=/root/.cache/ccache \
    OGSKEL_CMAKE_ARGS="-DOGSKEL_BUILD_TESTS=OFF -DOGSKEL_BUILD_BENCH=OFF" \
    bash scripts/quickstart.sh build \
 && cmake --install build --prefix /opt/ogskel

# Runtime stage: the shared libraries the two executables link (apt brings their
# own dependencies: libgrpc29, libssl3, libfmt9, libre2-9, libc-ares2 ...), the
# two executables, nothing else. tests/deploy checks this list against `ldd`.
FROM debian:12-slim AS runtime
ARG OGSKEL_VERSION=0.1.0
LABEL org.opencontainers.image.title="ogskel" \
      org.opencontainers.image.description="Curve skeletons of point clouds (Octree-graph, Cao & Xu 2015) as a gRPC service" \
      org.opencontainers.image.version="${OGSKEL_VERSION}" \
      org.opencontainers.image.base.name="docker.io/library/debian:12-slim"
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      ca-certificates \
      libabsl20220623 \
      libgrpc++1.51 \
      libprometheus-cpp-core1.0 \
      libprometheus-cpp-pull1.0 \
      libprotobuf32 \
      libspdlog1.10 \
      zlib1g \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 ogskel \
 && useradd --system --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
      --shell /usr/sbin/nologin ogskel
# ogskel runs its remote commands (the health check's `ogskel health`) through
# ogskel-remote from its own directory.
COPY --from=build /opt/ogskel/bin/ogskel-server /opt/ogskel/bin/ogskel /opt/ogskel/bin/ogskel-remote /usr/local/bin/

# A numeric user, so Kubernetes' runAsNonRoot can check it without /etc/passwd.
USER 10001:10001
# 50051: gRPC (ogskel.v1.Skeletonizer, health, reflection); 9090: Prometheus /metrics,
# plain HTTP without the token even with TLS on: publish it on loopback only, or keep it
# cluster-internal (deploy/ does both).
EXPOSE 50051 9090
ENV OGSKEL_ADDRESS=0.0.0.0:50051 \
    OGSKEL_METRICS_ADDRESS=0.0.0.0:9090 \
    OGSKEL_LOG_FORMAT=json
# grpc.health.v1 over plaintext: NOT_SERVING (exit 1) while draining. With TLS
# (OGSKEL_TLS_CERT) override it, e.g. compose healthcheck: ogskel health ... --tls-ca.
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
    CMD ["ogskel", "health", "--server", "127.0.0.1:50051", "--timeout", "3"]
# Exec form: ogskel-server is PID 1 and gets SIGTERM itself. PID 1 has no default
# signal actions, but the server blocks SIGTERM/SIGINT and takes them with
# sigwait(), which works there too: it drains (OGSKEL_DRAIN_SECONDS, 30 s) and
# exits 0. Give `docker stop` more than that: docker stop -t 35.
STOPSIGNAL SIGTERM
ENTRYPOINT ["ogskel-server"]
