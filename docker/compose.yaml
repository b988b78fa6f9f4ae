# glean-server with the shipped models, glean-sim, Prometheus scraping both, and Grafana with the
# glean dashboard.
#   docker compose -f docker/compose.yaml up --build
# The daemons listen on every interface of their containers (--host=0.0.0.0) in plaintext without
# tokens (--insecure): they are reachable only on this private compose network and through the
# ports published below, which bind to the host's loopback. To expose them beyond this host, run
# them with TLS and tokens instead (docker/README.md shows how).
# Metrics stay on the compose network; only the gRPC ports and the UIs are published.
services:
  glean-server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: glean-server
    command: ["--host=0.0.0.0", "--insecure", "--drain_timeout=30s", "--poll_interval=10s"]
    volumes:
      # The models, read-only: a new version dropped in is picked up within --poll_interval.
      - ../model_repository:/srv/glean/model_repository:ro
    read_only: true
    ports:
      - "127.0.0.1:50051:50051"
    # Longer than the drain timeout, so that running plans finish before a SIGKILL.
    stop_grace_period: 40s
    restart: unless-stopped

  glean-sim:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: glean-sim
    command: ["--host=0.0.0.0", "--insecure"]
    read_only: true
    ports:
      - "127.0.0.1:50052:50052"
    stop_grace_period: 20s
    restart: unless-stopped

  prometheus:
    image: prom/prometheus:v2.42.0
    command: ["--config.file=/etc/prometheus/prometheus.yml"]
    volumes:
      - ./prometheus.yml:/etc/prometheus/prometheus.yml:ro
    ports:
      - "127.0.0.1:9090:9090"
    depends_on:
      - glean-server
      - glean-sim

  grafana:
    image: grafana/grafana:9.5.2
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/glean-dashboard.json:/var/lib/grafana/dashboards/glean-dashboard.json:ro
    ports:
      - "127.0.0.1:3000:3000"
    depends_on:
      - prometheus
