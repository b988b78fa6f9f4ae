# With TLS and tokens the gRPC ports admit clients from anywhere.
- op: remove
  path: /spec/ingress/0/from
