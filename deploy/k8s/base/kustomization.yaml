# glean-server (2 replicas) and glean-sim in the namespace glean:
#   kubectl apply -k deploy/k8s/base   (plaintext inside the cluster, NetworkPolicy-fenced)
#   kubectl apply -k deploy/k8s/tls    (TLS and tokens from the Secret glean-tls)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: glean
resources:
  - namespace.yaml
  - model-repository.yaml
  - glean-server.yaml
  - glean-sim.yaml
  - network-policy.yaml
