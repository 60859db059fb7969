# ogskel with TLS and a bearer token:
#   deploy/k8s/overlays/tls/make-secrets.sh NAMESPACE   # once: CA, certificate, token
#   kubectl apply -n NAMESPACE -k deploy/k8s/overlays/tls
# make-secrets.sh writes secrets/ beside this file (git ignores it); the generators
# below turn those files into Secrets, mounted read-only into the pods.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
secretGenerator:
  # tls.crt + tls.key: the server's certificate (SANs: the Services and
  # 127.0.0.1 for the probes); ca.crt: the CA that signed it, for the probes
  # (and for OGSKEL_TLS_CLIENT_CA, see below).
  - name: ogskel-tls
    type: kubernetes.io/tls
    options:
      labels:
        app.kubernetes.io/name: ogskel
        app.kubernetes.io/part-of: ogskel
    files:
      - tls.crt=secrets/tls.crt
      - tls.key=secrets/tls.key
      - ca.crt=secrets/ca.crt
  - name: ogskel-auth
    options:
      labels:
        app.kubernetes.io/name: ogskel
        app.kubernetes.io/part-of: ogskel
    files:
      - token=secrets/auth-token
configMapGenerator:
  - name: ogskel-config
    behavior: merge
    literals:
      - OGSKEL_TLS_CERT=/etc/ogskel/tls/tls.crt
      - OGSKEL_TLS_KEY=/etc/ogskel/tls/tls.key
      - OGSKEL_AUTH_TOKEN_FILE=/etc/ogskel/auth/token
      # Mutual TLS: uncomment, and add "--tls-cert", "/etc/ogskel/tls/tls.crt",
      # "--tls-key", "/etc/ogskel/tls/tls.key" to both probes in
      # deployment-tls.yaml (make-secrets.sh's certificate allows client use).
      # - OGSKEL_TLS_CLIENT_CA=/etc/ogskel/tls/ca.crt
patches:
  - path: deployment-tls.yaml
    target:
      group: apps
      version: v1
      kind: Deployment
      name: ogskel
