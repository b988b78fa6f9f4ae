# The base with TLS and bearer tokens: both daemons read their certificate, key and token files
# from the Secret glean-tls, mounted read-only at /etc/glean/secrets, and admit clients from
# anywhere. Create the Secret first (deploy/k8s/README.md):
#   kubectl -n glean create secret generic glean-tls --from-file=tls.crt --from-file=tls.key \
#     --from-file=tokens --from-file=admin_tokens --from-file=metrics_auth
# `bases` and `patchesStrategicMerge`, which both kubectl 1.20's kustomize and today's read.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
bases:
  - ../base
patchesStrategicMerge:
  - glean-server-tls.yaml
  - glean-sim-tls.yaml
patchesJson6902:
  - target:
      group: networking.k8s.io
      version: v1
      kind: NetworkPolicy
      name: glean-daemons
    path: network-policy-open.yaml
