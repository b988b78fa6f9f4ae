# glean-server with the shipped models, glean-sim, and Prometheus scraping both.
#   docker compose -f docker/compose.yaml up --build
# Metrics stay on the compose network; only the gRPC ports and Prometheus's UI are published.
services:
  glean-server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: glean-server
    command: ["--drain_timeout=30s", "--poll_interval=10s"]
    ports:
      - "50051:50051"
    # Longer than the drain timeout, so that running plans finish before a SIGKILL.
    stop_grace_period: 40s
    restart: unless-stopped

  glean-sim:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: glean-sim
    ports:
      - "50052:50052"
    stop_grace_period: 20s
    restart: unless-stopped

  prometheus:
    image: prom/prometheus:v2.42.0
    command: ["--config.file=/etc/prometheus/prometheus.yml"]
    volumes:
      - ./prometheus.yml:/etc/prometheus/prometheus.yml:ro
    ports:
      - "9090:9090"
    depends_on:
      - glean-server
      - glean-sim
