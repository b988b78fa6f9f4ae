# `kubectl apply -k deploy/k8s` applies the base (base/: plaintext inside the cluster behind a
# NetworkPolicy); `kubectl apply -k deploy/k8s/tls` the same with TLS and tokens.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
bases:
  - base
