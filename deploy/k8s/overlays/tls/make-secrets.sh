#!/usr/bin/env bash
# make-secrets.sh NAMESPACE [NAME...]: the files the tls overlay turns into
# Secrets, in secrets/ beside this script (OGSKEL_SECRETS_DIR overrides):
#   ca.crt           the private CA's certificate (for the probes and clients)
#   tls.crt, tls.key the server's certificate, signed by the CA, for the ogskel
#                    and ogskel-headless Services in NAMESPACE (default:
#                    default), localhost and 127.0.0.1 (the probes), and each
#                    extra NAME: a DNS name or an IP address clients dial from
#                    outside the cluster (overlays/external); usable as a
#                    client certificate too (mutual TLS)
#   auth-token       a random bearer token (clients: --auth-token-file)
# The CA's key never goes into the repository tree: it is kept in
# OGSKEL_CA_DIR (default ${XDG_CONFIG_HOME:-~/.config}/ogskel/ca-NAMESPACE,
# mode 0700), and reused from there when it exists (to sign client
# certificates, or a new server certificate with other names: remove
# secrets/ and run again). Existing files in secrets/ are never overwritten.
# Needs openssl.
set -euo pipefail
namespace="${1:-default}"
if ! [[ "$namespace" =~ ^[a-z0-9]([-a-z0-9]*[a-z0-9])?$ ]]; then
  echo "make-secrets.sh: '$namespace' is not a Kubernetes namespace name" >&2
  exit 2
fi
shift $(( $# > 0 ? 1 : 0 ))
command -v openssl >/dev/null || { echo "make-secrets.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }

here="$(cd "$(dirname "$0")" && pwd)"
# The git checkout this script is in (none for a copy outside one).
repo="$(git -C "$here" rev-parse --show-toplevel 2>/dev/null || true)"
out="${OGSKEL_SECRETS_DIR:-$here/secrets}"
ca_dir="${OGSKEL_CA_DIR:-${XDG_CONFIG_HOME:-$HOME/.config}/ogskel/ca-$namespace}"

san="DNS:localhost,IP:127.0.0.1"
for svc in ogskel ogskel-headless; do
  san+=",DNS:$svc,DNS:$svc.$namespace,DNS:$svc.$namespace.svc,DNS:$svc.$namespace.svc.cluster.local"
done
for name in "$@"; do
  if [[ "$name" =~ ^[0-9]+\.[0-9]+\.[0-9]+\.[0-9]+$ || "$name" == *:* ]]; then
    san+=",IP:$name"
  elif [[ "$name" =~ ^(\*\.)?[A-Za-z0-9]([-A-Za-z0-9]*[A-Za-z0-9])?(\.[A-Za-z0-9]([-A-Za-z0-9]*[A-Za-z0-9])?)*$ ]]; then
    san+=",DNS:$name"
  else
    echo "make-secrets.sh: '$name' is neither a DNS name nor an IP address" >&2
    exit 2
  fi
done

mkdir -p "$out"
out="$(cd "$out" && pwd)"
for f in ca.crt tls.crt tls.key auth-token ca.key; do
  if [ -e "$out/$f" ]; then
    echo "make-secrets.sh: $out/$f exists; remove the old files to make new ones" >&2
    exit 1
  fi
done
ca_dir="$(realpath -m "$ca_dir")"
if [ -n "$repo" ]; then
  case "$ca_dir/" in
    "$repo"/*)
      echo "make-secrets.sh: OGSKEL_CA_DIR=$ca_dir is inside the repository ($repo): the CA key must not be" >&2
      exit 2
      ;;
  esac
fi
umask 077
mkdir -p "$ca_dir"
chmod 0700 "$ca_dir"
days=365

if [ -e "$ca_dir/ca.key" ] && [ -e "$ca_dir/ca.crt" ]; then
  echo "make-secrets.sh: signing with the CA in $ca_dir"
else
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days "$days" \
    -subj "/CN=ogskel CA ($namespace)" -keyout "$ca_dir/ca.key" -out "$ca_dir/ca.crt" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" 2>/dev/null
fi

cd "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
  -subj "/CN=ogskel.$namespace.svc" -keyout tls.key -out "$work/tls.csr" 2>/dev/null
printf '%s\n' "subjectAltName=$san" "basicConstraints=critical,CA:FALSE" \
  "keyUsage=critical,digitalSignature" "extendedKeyUsage=serverAuth,clientAuth" > "$work/tls.ext"
openssl x509 -req -in "$work/tls.csr" -CA "$ca_dir/ca.crt" -CAkey "$ca_dir/ca.key" \
  -CAcreateserial -CAserial "$work/ca.srl" -days "$days" -extfile "$work/tls.ext" -out tls.crt 2>/dev/null
cp "$ca_dir/ca.crt" ca.crt
openssl rand -hex 32 | tr -d '\n' > auth-token
chmod 0644 ca.crt tls.crt
echo "make-secrets.sh: wrote ca.crt tls.crt tls.key auth-token in $out (namespace $namespace," \
  "names ${san//,/ }); the CA key is in $ca_dir"
