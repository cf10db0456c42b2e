#!/usr/bin/env bash
# Installs stabnet's build and run dependencies from Debian 12's archive
# (Cyclone DDS only for the test in which another DDS implementation takes
# the stabilizer role, tests/interop/; python3, standard library only, for
# test scripts that read JSON and for the C API's Python module and its
# tests, python/ and tests/capi/; liboctave-dev for mkoctfile, which builds
# the C API's oct-file for the Octave language, octave/, and octave for
# octave-cli, which runs the Octave CPSS in its test, ctest capi_octave_cpss:
# about 50 MB to download, 150 MB installed; nftables for nft, which drops
# packets in the packet-loss test's own network namespace; fastdds-tools for
# `fastdds discovery`, the Discovery Server of the discovery_server test;
# clang and libclang-rt-14-dev for the libFuzzer targets of fuzz/, which
# `make test` builds and runs; openssl for scripts/make-security.sh, the
# certificates and signed documents of the secure mode, and its test).
# Idempotent: packages already present are not touched, and apt is not
# called at all when everything is installed.
#
# --bench also installs what `make bench` needs beyond the build:
# python3-sklearn (with numpy and scipy) for bench/identifier_vs_sklearn.py,
# the identifier's training beside scikit-learn's MLPRegressor.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libfastrtps-dev fastddsgen libfastcdr-dev
  libsundials-dev libeigen3-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  cyclonedds-dev cyclonedds-tools
  gnuplot-nox iproute2 nftables fastdds-tools
  python3
  liboctave-dev octave
  clang libclang-rt-14-dev
  openssl
)
if [ "${1:-}" = "--bench" ]; then
  PACKAGES+=(python3-sklearn)
elif [ -n "${1:-}" ]; then
  echo "install-deps: unknown option '$1' (known: --bench)" >&2
  exit 2
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
