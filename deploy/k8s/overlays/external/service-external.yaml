# A LoadBalancer Service for clients outside the cluster: TCP passthrough to
# the pods' gRPC port, so TLS ends at ogskel-server (the certificate must name
# what the stations dial: make-secrets.sh's extra names). It balances
# connections, not calls; --max-connection-age (300 s) makes long-lived
# clients reconnect, so they spread over the pods the HPA adds.
# externalTrafficPolicy Local keeps the client's address (the server's
# --max-uploads-per-peer counts per address; through the cluster's SNAT every
# client would be the node) and skips a hop; nodes without a pod fail the
# load balancer's health check and get no traffic.
apiVersion: v1
kind: Service
metadata:
  name: ogskel-external
  labels:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
    app.kubernetes.io/part-of: ogskel
  # Provider-specific settings go here, e.g. an internal load balancer only:
  # annotations:
  #   service.beta.kubernetes.io/aws-load-balancer-internal: "true"
spec:
  type: LoadBalancer
  externalTrafficPolicy: Local
  # Restrict who may connect (the stations' networks):
  # loadBalancerSourceRanges: ["192.0.2.0/24"]
  selector:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
