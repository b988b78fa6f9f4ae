# glean-server serving TLS with tokens from the Secret glean-tls. The kubelet's gRPC probe speaks
# plaintext only, so the probes here open a TCP connection to the TLS port instead.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: glean-server
spec:
  template:
    spec:
      securityContext:
        fsGroup: 10001
      containers:
        - name: glean-server
          args:
            - --host=0.0.0.0
            - --tls_cert=/etc/glean/secrets/tls.crt
            - --tls_key=/etc/glean/secrets/tls.key
            - --auth_token_file=/etc/glean/secrets/tokens
            - --admin_token_file=/etc/glean/secrets/admin_tokens
            # /metrics listens beyond loopback (the image's 0.0.0.0): a basic-auth password
            # guards it, and the Prometheus scrape job sends it (basic_auth).
            - --metrics_auth_file=/etc/glean/secrets/metrics_auth
            - --drain_timeout=30s
            - --poll_interval=30s
            - --planner_threads=2
          readinessProbe:
            grpc: null
            tcpSocket:
              port: 50051
          livenessProbe:
            grpc: null
            tcpSocket:
              port: 50051
          volumeMounts:
            - name: secrets
              mountPath: /etc/glean/secrets
              readOnly: true
      volumes:
        - name: secrets
          secret:
            secretName: glean-tls
            defaultMode: 0440
