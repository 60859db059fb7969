# Skeletonizing is CPU bound: scale on CPU against the request (1 core of 2
# workers). Scale down slowly: a pod leaving drains its jobs first.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: ogskel
  labels:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
    app.kubernetes.io/part-of: ogskel
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: ogskel
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
