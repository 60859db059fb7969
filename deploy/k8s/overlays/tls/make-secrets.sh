#!/usr/bin/env bash
# make-secrets.sh [NAMESPACE]: the files the tls overlay turns into Secrets, in
# secrets/ beside this script (OGSKEL_SECRETS_DIR overrides):
#   ca.crt, ca.key   a private CA (keep ca.key to sign client certificates)
#   tls.crt, tls.key the server's certificate, signed by the CA, for the ogskel
#                    and ogskel-headless Services in NAMESPACE (default: default),
#                    localhost and 127.0.0.1 (the probes); usable as a client
#                    certificate too (mutual TLS)
#   auth-token       a random bearer token (clients: --auth-token-file)
# Existing files are never overwritten. Needs openssl.
set -euo pipefail
namespace="${1:-default}"
if ! [[ "$namespace" =~ ^[a-z0-9]([-a-z0-9]*[a-z0-9])?$ ]]; then
  echo "make-secrets.sh: '$namespace' is not a Kubernetes namespace name" >&2
  exit 2
fi
command -v openssl >/dev/null || { echo "make-secrets.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }
out="${OGSKEL_SECRETS_DIR:-$(cd "$(dirname "$0")" && pwd)/secrets}"
mkdir -p "$out"
cd "$out"
for f in ca.crt ca.key tls.crt tls.key auth-token; do
  if [ -e "$f" ]; then
    echo "make-secrets.sh: $out/$f exists; remove the old files to make new ones" >&2
    exit 1
  fi
done
umask 077
days=365
san="DNS:localhost,IP:127.0.0.1"
for svc in ogskel ogskel-headless; do
  san+=",DNS:$svc,DNS:$svc.$namespace,DNS:$svc.$namespace.svc,DNS:$svc.$namespace.svc.cluster.local"
done

openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days "$days" \
  -subj "/CN=ogskel CA" -keyout ca.key -out ca.crt \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" 2>/dev/null
openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
  -subj "/CN=ogskel.$namespace.svc" -keyout tls.key -out tls.csr 2>/dev/null
printf '%s\n' "subjectAltName=$san" "basicConstraints=critical,CA:FALSE" \
  "keyUsage=critical,digitalSignature" "extendedKeyUsage=serverAuth,clientAuth" > tls.ext
openssl x509 -req -in tls.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days "$days" \
  -extfile tls.ext -out tls.crt 2>/dev/null
rm -f tls.csr tls.ext ca.srl
openssl rand -hex 32 | tr -d '\n' > auth-token
chmod 0644 ca.crt tls.crt
echo "make-secrets.sh: wrote ca.crt ca.key tls.crt tls.key auth-token in $out (namespace $namespace)"
