# glean-sim: the arm simulator, behind a headless Service like glean-server
# (dns:///glean-sim.glean.svc.cluster.local:50052).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: glean-sim
  labels:
    app.kubernetes.io/name: glean-sim
    app.kubernetes.io/part-of: glean
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: glean-sim
  template:
    metadata:
      labels:
        app.kubernetes.io/name: glean-sim
        app.kubernetes.io/part-of: glean
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9465"
        prometheus.io/path: /metrics
    spec:
      terminationGracePeriodSeconds: 20
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: glean-sim
          image: glean-sim:0.1.0
          # The image's entrypoint is `glean-sim serve --port=50052
          # --metrics_address=0.0.0.0:9465`.
          args:
            - --host=0.0.0.0
            - --insecure
          ports:
            - name: grpc
              containerPort: 50052
            - name: metrics
              containerPort: 9465
          readinessProbe:
            grpc:
              port: 50052
              service: glean.v1.Simulator
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50052
              service: glean.v1.Simulator
            initialDelaySeconds: 5
            periodSeconds: 15
            timeoutSeconds: 5
            failureThreshold: 4
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 512Mi
          securityContext:
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 16Mi
---
apiVersion: v1
kind: Service
metadata:
  name: glean-sim
  labels:
    app.kubernetes.io/name: glean-sim
    app.kubernetes.io/part-of: glean
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: glean-sim
  ports:
    - name: grpc
      port: 50052
      targetPort: grpc
      appProtocol: grpc
