# The model repository (<model>/<version>/model.pb), shared read-only by every glean-server
# replica. ReadOnlyMany so that replicas on different nodes mount it; fill it from a pod that
# mounts it read-write (deploy/k8s/README.md). The server polls it for new versions.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: glean-model-repository
  labels:
    app.kubernetes.io/part-of: glean
spec:
  accessModes: ["ReadOnlyMany"]
  resources:
    requests:
      storage: 1Gi
