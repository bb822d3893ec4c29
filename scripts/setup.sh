#!/bin/sh
# Installs the Debian 12 packages driftflow builds against. Idempotent: when
# everything is present it prints nothing and touches nothing.
set -eu
packages="cmake ninja-build g++ pkg-config make
libeigen3-dev libboost-dev libboost-program-options-dev libboost-filesystem-dev
libprotobuf-dev protobuf-compiler libzmq3-dev cppzmq-dev
libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev libssl-dev valgrind
python3-yaml pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
chromium chromium-driver"
# `setup.sh fuzz`: only the compiler and runtime of the libFuzzer targets
# (scripts/fuzz.sh, docs/reliability.md).
if [ "${1:-}" = "fuzz" ]; then
  packages="clang libclang-rt-14-dev"
fi
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: missing packages:$missing (run as root or install them with apt-get)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >/dev/null
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends $missing >/dev/null
