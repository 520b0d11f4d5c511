#!/usr/bin/env bash
# Installs client/python into a fresh virtual environment, as a user would on Debian 12:
#   python3 -m venv --system-site-packages VENV   (Debian's grpcio, protobuf and numpy)
#   VENV/bin/pip install --no-build-isolation ./client/python
# with --no-index, so that nothing can come from a package index: the build uses Debian's
# setuptools and wheel, the dependencies must already be installed. Then imports the package
# from outside the source tree.
#
#   tests/clients/install_python_package.sh VENV [PYTHON]   (PYTHON: default /usr/bin/python3)
set -euo pipefail
venv="$1"
python="${2:-/usr/bin/python3}"
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
rm -rf "$venv"
"$python" -m venv --system-site-packages "$venv"
"$venv/bin/pip" install --no-build-isolation --no-index --no-cache-dir "$repo/client/python"
cd /
"$venv/bin/python" -c 'import graspd_client, graspd_client._proto.graspd_pb2_grpc as g
print("installed", graspd_client.__file__)'
