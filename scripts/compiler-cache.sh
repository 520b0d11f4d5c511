# Sourced by build.sh and fuzz.sh: compile through ccache (installed by bootstrap.sh) when it is
# there, so a clean clone, a second preset or a worktree recompiles only the files that changed.
# Paths under the checkout are hashed relative to it (CCACHE_BASEDIR) and the build directory is
# left out of the hash (CCACHE_NOHASHDIR), so two clones at different paths share every object;
# what ccache cannot see through (a -D holding an absolute path, as the tests' data directory)
# simply misses. CMake reads the launcher variables when a build directory is first configured.
# GRASPD_NO_CCACHE=1 compiles without it.
if [[ "${GRASPD_NO_CCACHE:-}" != 1 ]] && command -v ccache >/dev/null 2>&1; then
  export CMAKE_C_COMPILER_LAUNCHER=ccache CMAKE_CXX_COMPILER_LAUNCHER=ccache
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
  export CCACHE_NOHASHDIR=true
  # Release, ASan, TSan and fuzz objects of a few trees fit; ccache evicts the oldest beyond.
  export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-8G}"
fi
