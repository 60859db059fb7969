# ogskel on Kubernetes, plaintext gRPC inside the cluster:
#   kubectl apply -k deploy/k8s/base            (TLS and a token: overlays/tls)
# The image: build it with the repository's Dockerfile and push it where the
# cluster pulls from, then point `images` below at it (or `kustomize edit set image`).
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service.yaml
  - service-headless.yaml
  - hpa.yaml
  - pdb.yaml
images:
  - name: ogskel
    newName: ogskel
    newTag: 0.1.0
# The server's flags as OGSKEL_<FLAG> variables (ogskel-server --help). A
# generated name (with a content hash) rolls the pods when a value changes.
configMapGenerator:
  - name: ogskel-config
    options:
      labels:
        app.kubernetes.io/name: ogskel
        app.kubernetes.io/part-of: ogskel
    literals:
      - OGSKEL_ADDRESS=0.0.0.0:50051
      # Plain HTTP, no token: only the ClusterIP Service (cluster-internal)
      # carries this port, never the external one (overlays/external).
      - OGSKEL_METRICS_ADDRESS=0.0.0.0:9090
      # Workers = the CPU limit of the container (deployment.yaml); 0 would mean
      # every core of the node.
      - OGSKEL_WORKERS=2
      - OGSKEL_QUEUE_DEPTH=16
      - OGSKEL_MAX_POINTS=20000000
      - OGSKEL_MAX_MESSAGE_BYTES=4194304
      # 256 MiB of buffered points (12 bytes each). A job peaks at about 40 bytes
      # per point at the default K, so the memory limit is >= budget * 40/12 + 128 MiB.
      - OGSKEL_MEMORY_BUDGET_BYTES=268435456
      # terminationGracePeriodSeconds (deployment.yaml) must exceed this plus
      # the preStop delay.
      - OGSKEL_DRAIN_SECONDS=30
      # Connections are closed after 5 min (calls on them get 10 min to
      # finish), so clients of ogskel-headless re-resolve and reach the pods
      # the HPA added; idle ones after 1 min; an upload silent for 30 s ends.
      - OGSKEL_MAX_CONNECTION_AGE=300
      - OGSKEL_MAX_CONNECTION_AGE_GRACE=600
      - OGSKEL_CONNECTION_IDLE_TIMEOUT=60
      - OGSKEL_UPLOAD_IDLE_TIMEOUT=30
      - OGSKEL_LOG_FORMAT=json
      - OGSKEL_LOG_LEVEL=info
