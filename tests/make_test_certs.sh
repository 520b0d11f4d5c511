#!/usr/bin/env bash
# Writes throw-away TLS material for the graspd security tests into DIR (created if needed), with
# the openssl CLI: ca.pem/ca.key (a test CA), server.pem/server.key (signed by it, for 127.0.0.1
# and localhost: SAN IP:127.0.0.1, DNS:localhost), client.pem/client.key (a client certificate
# signed by it, for mutual TLS), other-ca.pem (an unrelated CA) and other-client.pem/.key
# (a client certificate signed by the unrelated CA). EC P-256 keys, valid for 2 days.
#
#   tests/make_test_certs.sh /tmp/certs
set -euo pipefail
dir="$1"
mkdir -p "$dir"
cd "$dir"
key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
ca() {  # NAME CN
  key "$1.key"
  openssl req -x509 -new -key "$1.key" -out "$1.pem" -days 2 -subj "/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign"
}
leaf() {  # NAME CN CA EXTENSIONS
  key "$1.key"
  openssl req -new -key "$1.key" -out "$1.csr" -subj "/CN=$2"
  printf '%s\n' "basicConstraints=CA:FALSE" "$4" >"$1.ext"
  openssl x509 -req -in "$1.csr" -CA "$3.pem" -CAkey "$3.key" -set_serial "0x$(openssl rand -hex 8)" \
    -days 2 -extfile "$1.ext" -out "$1.pem" 2>/dev/null
  rm -f "$1.csr" "$1.ext"
}
ca ca "graspd test CA"
ca other-ca "unrelated test CA"
leaf server localhost ca "subjectAltName=IP:127.0.0.1,DNS:localhost
extendedKeyUsage=serverAuth"
leaf client graspd-test-client ca "extendedKeyUsage=clientAuth"
leaf other-client graspd-other-client other-ca "extendedKeyUsage=clientAuth"
chmod 600 ./*.key
