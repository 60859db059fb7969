# ogskel with Docker Compose. From the repository root:
#   docker compose -f deploy/compose.yaml up --build -d
#   docker compose -f deploy/compose.yaml port ogskel 50051   # the host port it got
#   ogskel health --server localhost:<that port>
#
# Scaling: the service publishes its container ports on ephemeral host ports
# (no fixed host port; metrics on 127.0.0.1 only), so several replicas can run
# side by side:
#   docker compose -f deploy/compose.yaml up -d --scale ogskel=3
# Inside the compose network the name `ogskel` resolves to every replica, and the
# ogskel client spreads calls round robin over all of them with
# dns:///ogskel:50051; the `client` profile below is an example:
#   docker compose -f deploy/compose.yaml run --rm client
#
# Settings are OGSKEL_<FLAG> variables (ogskel-server --help). Memory: a job needs
# about 40 bytes per point at the default K (bench/RESULTS.md) while the budget
# counts the 12 bytes per buffered point, so the limit is at least
# budget * 40 / 12 plus ~128 MiB for the process itself (tests/deploy checks it).
services:
  ogskel:
    build:
      context: ..
      dockerfile: Dockerfile
    image: ogskel:0.1.0
    ports:
      - "50051"             # gRPC
      # Prometheus /metrics: plain HTTP without the token, so on the host's
      # loopback only (a Prometheus in this compose network reaches ogskel:9090).
      - "127.0.0.1::9090"
    environment:
      OGSKEL_ADDRESS: "0.0.0.0:50051"
      OGSKEL_METRICS_ADDRESS: "0.0.0.0:9090"
      OGSKEL_WORKERS: "2"
      OGSKEL_QUEUE_DEPTH: "16"
      OGSKEL_MEMORY_BUDGET_BYTES: "268435456"   # 256 MiB of buffered points
      OGSKEL_DRAIN_SECONDS: "30"
      OGSKEL_LOG_FORMAT: "json"
      OGSKEL_LOG_LEVEL: "info"
    healthcheck:
      test: ["CMD", "ogskel", "health", "--server", "127.0.0.1:50051", "--timeout", "3"]
      interval: 10s
      timeout: 5s
      retries: 3
      start_period: 5s
    # SIGTERM starts the drain (health NOT_SERVING, jobs get OGSKEL_DRAIN_SECONDS);
    # Compose waits this long before SIGKILL: the drain plus a margin.
    stop_signal: SIGTERM
    stop_grace_period: 35s
    # No init: the server is PID 1 and handles SIGTERM itself.
    read_only: true
    user: "10001:10001"
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    restart: unless-stopped
    deploy:
      resources:
        limits:
          cpus: "2"
          memory: 1536M
        reservations:
          cpus: "1"
          memory: 1024M

  # An example client in the same network (started only with --profile client
  # or `docker compose run client`). It resolves dns:///ogskel:50051 to every
  # replica; its calls (e.g. `skeletonize ... --jobs 4`) go round robin over them.
  client:
    image: ogskel:0.1.0
    profiles: [client]
    depends_on:
      ogskel:
        condition: service_healthy
    entrypoint: ["ogskel"]
    command: ["server-info", "--server", "dns:///ogskel:50051"]
    read_only: true
    user: "10001:10001"
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
