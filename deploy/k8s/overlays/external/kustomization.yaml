# ogskel reachable from outside the cluster (scanning stations on the site's
# network), with TLS and the bearer token of overlays/tls:
#   deploy/k8s/overlays/tls/make-secrets.sh NAMESPACE ogskel.example.com 203.0.113.7
#   kubectl apply -n NAMESPACE -k deploy/k8s/overlays/external
# The extra names (or addresses) are those the stations use: they go into the
# server certificate. A station then runs
#   ogskel skeletonize scan.ply --server ogskel.example.com:50051 \
#     --tls-ca ca.crt --auth-token-file token
# Only gRPC is exposed; /metrics stays on the ClusterIP Service.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../tls
  - service-external.yaml
