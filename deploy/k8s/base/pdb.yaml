# Voluntary disruptions (node drains, upgrades) keep one pod serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: ogskel
  labels:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
    app.kubernetes.io/part-of: ogskel
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: ogskel
      app.kubernetes.io/component: server
