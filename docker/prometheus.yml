# Prometheus scraping glean-server and glean-sim on the compose network (docker/compose.yaml).
global:
  scrape_interval: 15s
  evaluation_interval: 15s

scrape_configs:
  - job_name: glean-server
    static_configs:
      - targets: ["glean-server:9464"]
  - job_name: glean-sim
    static_configs:
      - targets: ["glean-sim:9465"]
