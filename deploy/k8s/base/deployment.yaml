apiVersion: apps/v1
kind: Deployment
metadata:
  name: ogskel
  labels:
    app.kubernetes.io/name: ogskel
    app.kubernetes.io/component: server
    app.kubernetes.io/part-of: ogskel
    app.kubernetes.io/version: "0.1.0"
spec:
  # No `replicas`: the HorizontalPodAutoscaler (hpa.yaml, 2 .. 10) owns the
  # scale. A replicas field here would reset it on every `kubectl apply`.
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: ogskel
      app.kubernetes.io/component: server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ogskel
        app.kubernetes.io/component: server
        app.kubernetes.io/part-of: ogskel
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      # On deletion the pod leaves the Services' endpoints while the preStop
      # hook (below, 5 s) keeps the server serving, so clients stop choosing
      # it before it refuses calls. Then SIGTERM starts the drain: health goes
      # NOT_SERVING, new calls are refused and running and queued jobs get
      # OGSKEL_DRAIN_SECONDS (30) to finish. The kubelet waits this long, from
      # the preStop on, before SIGKILL: 5 + 30 + 10 s for the exit.
      terminationGracePeriodSeconds: 45
      automountServiceAccountToken: false
      # No <SERVICE>_PORT... variables: the Service is named ogskel, and those
      # would look like the server's own OGSKEL_* settings.
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: ogskel
          image: ogskel
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: ogskel-config
          lifecycle:
            preStop:
              exec:
                command: ["sleep", "5"]
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9090
              protocol: TCP
          # grpc.health.v1 probes by the kubelet (plaintext; overlays/tls swaps
          # them for `ogskel health` with the CA). Readiness asks for the service
          # by name, liveness for the whole server ("").
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            grpc:
              port: 50051
              service: ogskel.v1.Skeletonizer
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          # Requests/limits follow the ConfigMap: CPU limit = OGSKEL_WORKERS,
          # memory limit >= OGSKEL_MEMORY_BUDGET_BYTES * 40/12 + 128 MiB.
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 1536Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities:
              drop: ["ALL"]
