#!/usr/bin/env bash
# with_server.sh with TLS and a bearer token: makes throw-away certificates
# (tests/make_test_certs.sh) and a random token file in a temporary directory, exports
# GRASPD_TEST_CERTS (the directory: ca.pem, other-ca.pem, client.pem, client.key, ...) and
# GRASPD_TEST_TOKEN_FILE, then runs with_server.sh with --tls_cert_file, --tls_key_file and
# --auth_token_file added to the graspd flags.
#
#   tests/clients/with_tls_server.sh build/server/graspd [graspd flags...] -- python3 test.py
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
graspd_bin="$1"
shift
certs=$(mktemp -d)
trap 'rm -rf "$certs"' EXIT
if ! "$here/../make_test_certs.sh" "$certs"; then
  echo "with_tls_server.sh: cannot make test certificates (is openssl installed?)" >&2
  exit 1
fi
printf 'tok-%s\n' "$(openssl rand -hex 16)" >"$certs/token"
export GRASPD_TEST_CERTS="$certs" GRASPD_TEST_TOKEN_FILE="$certs/token"
"$here/with_server.sh" "$graspd_bin" --tls_cert_file "$certs/server.pem" \
  --tls_key_file "$certs/server.key" --auth_token_file "$certs/token" "$@"
