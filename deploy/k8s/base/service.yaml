# One stable address for the service. Kubernetes balances connections, not
# calls: a gRPC client keeps one HTTP/2 connection, so all its calls reach one
# pod. Clients that should spread calls use ogskel-headless (service-headless.yaml).
apiVersion: v1
kind: Service
metadata:
  name: ogskel
  labels:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
    app.kubernetes.io/part-of: ogskel
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9090
      targetPort: metrics
      protocol: TCP
      appProtocol: http
