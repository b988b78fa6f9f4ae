# glean-server: two replicas behind a headless Service, so that clients resolve every pod
# (dns:///glean-server.glean.svc.cluster.local:50051) and spread plans with round_robin; a plan
# is one long stream, which a kube-proxy ClusterIP would pin to one pod per connection.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: glean-server
  labels:
    app.kubernetes.io/name: glean-server
    app.kubernetes.io/part-of: glean
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: glean-server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: glean-server
        app.kubernetes.io/part-of: glean
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      # Longer than --drain_timeout: running plans finish before the SIGKILL.
      terminationGracePeriodSeconds: 45
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: glean-server
          image: glean-server:0.1.0
          # The image's entrypoint sets --model_repository=/srv/glean/model_repository,
          # --port=50051 and --metrics_address=0.0.0.0:9464.
          # Plaintext inside the cluster: the NetworkPolicy (network-policy.yaml) admits only
          # this namespace's pods; tls/ serves TLS with tokens instead.
          args:
            - --host=0.0.0.0
            - --insecure
            - --drain_timeout=30s
            - --poll_interval=30s
            - --planner_threads=2
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9464
          # gRPC probes (Kubernetes >= 1.24) ask the health service; it turns NOT_SERVING when
          # a drain begins, so the pod leaves the Service before it stops.
          readinessProbe:
            grpc:
              port: 50051
              service: glean.v1.Planner
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
              service: glean.v1.Planner
            initialDelaySeconds: 10
            periodSeconds: 15
            timeoutSeconds: 5
            failureThreshold: 4
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: model-repository
              mountPath: /srv/glean/model_repository
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: model-repository
          persistentVolumeClaim:
            claimName: glean-model-repository
            readOnly: true
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 16Mi
---
apiVersion: v1
kind: Service
metadata:
  name: glean-server
  labels:
    app.kubernetes.io/name: glean-server
    app.kubernetes.io/part-of: glean
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: glean-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: grpc
---
# At most one replica down at a time for a node drain.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: glean-server
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: glean-server
