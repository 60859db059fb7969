# Headless: DNS returns every ready pod's address, so the ogskel client
# (dns:///ogskel-headless.<namespace>.svc:50051) balances calls round robin over
# all of them and re-resolves as pods come and go.
apiVersion: v1
kind: Service
metadata:
  name: ogskel-headless
  labels:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
    app.kubernetes.io/part-of: ogskel
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
