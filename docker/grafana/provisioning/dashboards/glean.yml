# Loads docker/grafana/glean-dashboard.json (mounted at /var/lib/grafana/dashboards) into Grafana.
apiVersion: 1
providers:
  - name: glean
    type: file
    disableDeletion: true
    allowUiUpdates: false
    options:
      path: /var/lib/grafana/dashboards
