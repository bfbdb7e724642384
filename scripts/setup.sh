#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages only), builds kerf in Release and installs
# the kerf executable into /usr/local/bin (on the PATH; KERF_PREFIX=DIR installs into
# DIR/bin instead) and its Python module. Idempotent: packages already present are not
# reinstalled; the build is incremental.
set -euo pipefail
cd "$(dirname "$0")/.."

PKGS=(g++ cmake make pkg-config git
      libeigen3-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev zlib1g-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      libopenmpi-dev openmpi-bin
      python3 python3-numpy python3-matplotlib python3-vtk9
      python3-dev pybind11-dev python3-pybind11 python3-pandas python3-pytest)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
if ((${#missing[@]})); then
  echo "kerf setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
prefix="${KERF_PREFIX:-/usr/local}"
[ -w "$prefix" ] && SUDO=""
$SUDO cmake --install build/release --prefix "$prefix" --component Unspecified >/dev/null
echo "kerf setup: $("$prefix/bin/kerf" --version) is $prefix/bin/kerf"
# The Python module kerf into /usr/bin/python3's site directory (python/CMakeLists.txt), so
# that `python3 -c "import kerf"` works; a second call replaces it.
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO cmake --install build/release --component python >/dev/null
