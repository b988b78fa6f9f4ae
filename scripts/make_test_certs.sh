#!/usr/bin/env bash
# Writes throwaway TLS material for tests and local trials into DIR:
#   ca.pem / ca.key            a test CA
#   server.pem / server.key    signed by it, for localhost, 127.0.0.1, ::1, glean-server, glean-sim
#   client.pem / client.key    signed by it, for mutual TLS (CN glean-client)
#   other_ca.pem / other_ca.key  an unrelated CA, whose trust must not reach the server
# Keys are unencrypted EC P-256; certificates last 30 days. Never use these in production.
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: $0 DIR" >&2
  exit 2
fi
dir=$1
mkdir -p "$dir"
cd "$dir"

new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

make_ca() {  # name, subject
  new_key "$1.key"
  openssl req -x509 -new -key "$1.key" -sha256 -days 30 -subj "$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -out "$1.pem"
}

sign() {  # name, subject, extensions file
  new_key "$1.key"
  openssl req -new -key "$1.key" -subj "$2" -out "$1.csr"
  openssl x509 -req -in "$1.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -sha256 -days 30 \
    -extfile "$3" -out "$1.pem" 2>/dev/null
  rm -f "$1.csr"
}

make_ca ca "/CN=glean test CA"
make_ca other_ca "/CN=glean unrelated test CA"

cat > server.ext <<'EXT'
basicConstraints=CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=serverAuth
subjectAltName=DNS:localhost,DNS:glean-server,DNS:glean-sim,IP:127.0.0.1,IP:::1
EXT
cat > client.ext <<'EXT'
basicConstraints=CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=clientAuth
EXT
sign server "/CN=glean-server" server.ext
sign client "/CN=glean-client" client.ext
rm -f server.ext client.ext ca.srl
chmod 600 ./*.key
echo "make_test_certs: wrote ca, server, client and other_ca certificates and keys to $dir"
