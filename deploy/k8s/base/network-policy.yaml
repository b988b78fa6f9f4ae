# The daemons' gRPC ports admit only pods of this namespace (they serve plaintext without
# tokens in the base); the metrics ports admit any pod, for a Prometheus elsewhere.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: glean-daemons
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/part-of: glean
  policyTypes: ["Ingress"]
  ingress:
    - from:
        - podSelector: {}
      ports:
        - port: 50051
        - port: 50052
    - from:
        - namespaceSelector: {}
      ports:
        - port: 9464
        - port: 9465
