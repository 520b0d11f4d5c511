#!/bin/bash
# link_dependencies_test.sh LINK_CLOSURES BINARY...
# Fails if the link closures CMake wrote (lines "target: entry") or the shared libraries ldd
# finds for any BINARY include CGAL, assimp, gmp or mpfr, or a core library that links them
# (tests/build/CMakeLists.txt).
set -euo pipefail
closures=$1
shift

# Core libraries the client side must not link: the solver and the mesh readers (CGAL via
# graspd_cgal, assimp via graspd_mesh_gltf). graspd_core_types is the part it may link.
forbidden_targets='graspd_(core|mesh|mesh_io|mesh_gltf|cgal|hierarchy|search|quality|baselines|certificate|server_core|service)'
forbidden_libraries='cgal|assimp|gmp|mpfr'

status=0
if [[ ! -s $closures ]]; then
  echo "FAIL: $closures is missing or empty" >&2
  exit 1
fi
if bad=$(grep -E ": (${forbidden_targets})\$" "$closures"); then
  echo "FAIL: links a core library with CGAL or assimp behind it:" >&2
  echo "$bad" >&2
  status=1
fi
if bad=$(grep -iE ": .*(${forbidden_libraries})" "$closures"); then
  echo "FAIL: links CGAL, assimp, gmp or mpfr:" >&2
  echo "$bad" >&2
  status=1
fi
echo "link closures ($closures): $(cut -d: -f1 "$closures" | sort | uniq -c | tr -s ' ' | paste -sd, -) entries checked"

for binary in "$@"; do
  libraries=$(ldd "$binary")
  if bad=$(grep -iE "lib(${forbidden_libraries})" <<<"$libraries"); then
    echo "FAIL: $(basename "$binary") loads CGAL, assimp, gmp or mpfr:" >&2
    echo "$bad" >&2
    status=1
  else
    echo "$(basename "$binary"): $(wc -l <<<"$libraries") shared libraries, none of CGAL, assimp, gmp, mpfr"
  fi
done
exit $status
