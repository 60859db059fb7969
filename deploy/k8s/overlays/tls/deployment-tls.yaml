# JSON patch (RFC 6902) of the base Deployment: mount the two Secrets read-only
# and replace the gRPC probes, which the kubelet sends in plaintext, with
# `ogskel health` over TLS, verified with the CA. The health service needs no
# token. The certificate must name 127.0.0.1 (make-secrets.sh does).
- op: add
  path: /spec/template/spec/volumes
  value:
    - name: tls
      secret:
        secretName: ogskel-tls
        defaultMode: 0440
    - name: auth
      secret:
        secretName: ogskel-auth
        defaultMode: 0440
- op: add
  path: /spec/template/spec/containers/0/volumeMounts
  value:
    - name: tls
      mountPath: /etc/ogskel/tls
      readOnly: true
    - name: auth
      mountPath: /etc/ogskel/auth
      readOnly: true
- op: replace
  path: /spec/template/spec/containers/0/startupProbe
  value:
    exec:
      command: ["ogskel", "health", "--server", "127.0.0.1:50051", "--tls-ca", "/etc/ogskel/tls/ca.crt", "--timeout", "2"]
    periodSeconds: 2
    timeoutSeconds: 3
    failureThreshold: 30
- op: replace
  path: /spec/template/spec/containers/0/readinessProbe
  value:
    exec:
      command: ["ogskel", "health", "--server", "127.0.0.1:50051", "--tls-ca", "/etc/ogskel/tls/ca.crt", "--timeout", "2"]
    periodSeconds: 5
    timeoutSeconds: 3
    failureThreshold: 2
- op: replace
  path: /spec/template/spec/containers/0/livenessProbe
  value:
    exec:
      command: ["ogskel", "health", "--server", "127.0.0.1:50051", "--tls-ca", "/etc/ogskel/tls/ca.crt", "--timeout", "4"]
    periodSeconds: 10
    timeoutSeconds: 5
    failureThreshold: 3
