#!/usr/bin/env bash
# Installs the Debian packages frugal needs, only when one is missing.
# Quiet when there is nothing to do; `apt-get update` runs once, before the first install.
set -euo pipefail
# libtinyxml2-dev: frugal reads URDF and MJCF files itself (URDF <mimic>, <limit effort velocity>, which
# MuJoCo 2.2.2 drops; in-memory edits of the model). It adds no runtime library: Debian's libmujoco2.2.2
# already links libtinyxml2.so.9.
PKGS=(cmake g++ make pkg-config
      libeigen3-dev libmujoco-dev libqhull-dev libtinyxml2-dev
      libgl-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libglx-mesa0
      libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libfmt-dev libpng-dev
      gnuplot-nox parallel python3-cvxopt python3-numpy python3-dev python3-pybind11
      clang-14 libclang-rt-14-dev)   # the sanitizer and fuzzing builds (scripts/sanitize.sh, fuzz.sh)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "frugal: installing missing Debian packages: ${missing[*]}"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
