#!/usr/bin/env bash
# Installs porosph's build and test dependencies from Debian 12 packages.
# Idempotent: packages already present are left alone and apt is not touched.
#
#   scripts/install-deps.sh           what `make run` and `make test` need
#   scripts/install-deps.sh --fuzz    and clang with libFuzzer and its sanitizer runtimes
#                                     (`make fuzz`, .ci/run). libclang-rt-14-dev holds
#                                     libFuzzer and ASan for clang; clang only recommends it, so
#                                     --no-install-recommends would leave it out.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  libhypre-dev
  python3-numpy python3-matplotlib python3-vtk9 python3-yaml
)
for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=(clang libclang-rt-14-dev) ;;
    *) echo "install-deps: unknown option '$arg' (known: --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
