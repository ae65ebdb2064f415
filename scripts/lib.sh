# Shared set-up for scripts/demo, scripts/test and scripts/bench: Debian packages, configure,
# build. Sourced, not run.
set -euo pipefail

COHANDLE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
COHANDLE_BUILD="${COHANDLE_BUILD:-$COHANDLE_ROOT/build}"

# The Debian 12 packages the build needs (jq: scripts/sdk-check reads JSON output with it;
# nodejs, npm and chromium: the report bundle and its browser test, docs/report.md; libssl-dev:
# SHA-256 for the stage cache; libcpp-httplib-dev: the HTTP server of cohandle serve, docs/editor.md;
# libnanoflann-dev: the k-d tree of mean shift; libopenmpi-dev and openmpi-bin: cohandle run --mpi,
# docs/cluster.md).
COHANDLE_PACKAGES=(
  cmake ninja-build g++ pkg-config ccache
  libeigen3-dev libcgal-dev libceres-dev libtet1.5-dev libsuitesparse-dev libyaml-cpp-dev
  libboost-dev libboost-filesystem-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libtinyobjloader-dev libtinygltf-dev libstb-dev
  libnlopt-dev libsuitesparse-dev libglpk-dev libssl-dev libcpp-httplib-dev jq libnanoflann-dev
  libopenmpi-dev openmpi-bin
  nodejs chromium
)
# The report's browser code (web/) is bundled with npm packages, and its test drives Chromium.
# Some nodejs builds bring npm with them (and conflict with Debian's npm): add npm only when the
# machine has no npm command.
command -v npm >/dev/null 2>&1 || COHANDLE_PACKAGES+=(npm)

cohandle_install_packages() {
  local missing=()
  local p
  for p in "${COHANDLE_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "cohandle needs these Debian packages, which are missing:" >&2
    echo "  sudo apt-get install -y ${missing[*]}" >&2
    echo "Run that line, then run this script again." >&2
    exit 2
  fi
  echo "== installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

cohandle_build() {
  local generator=()
  command -v ninja >/dev/null && generator=(-G Ninja)
  if [ ! -f "$COHANDLE_BUILD/CMakeCache.txt" ]; then
    echo "== configuring in $COHANDLE_BUILD"
    cmake -S "$COHANDLE_ROOT" -B "$COHANDLE_BUILD" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
  elif [ "$#" -gt 0 ]; then
    # An existing tree takes the caller's settings too (e.g. the sanitizer build's flags).
    cmake -S "$COHANDLE_ROOT" -B "$COHANDLE_BUILD" "$@" >/dev/null
  fi
  echo "== building"
  # ccache shares results between clones and worktrees when paths are relative to this base.
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$COHANDLE_ROOT}"
  cmake --build "$COHANDLE_BUILD" --parallel "$(nproc)"
}
