#!/usr/bin/env bash
# Installs, from Debian bookworm's own packages, everything pfwheel needs to
# build, test and post-process. Idempotent; run as root.
set -euo pipefail
pkgs=(cmake make g++ git pkg-config
      libeigen3-dev libhdf5-dev hdf5-tools libbullet-dev libyaml-cpp-dev
      libcli11-dev nlohmann-json3-dev libgtest-dev libceres-dev
      clang libomp-dev
      python3-numpy python3-scipy python3-h5py python3-matplotlib python3-pytest)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all packages present"
fi
