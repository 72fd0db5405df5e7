#!/usr/bin/env bash
# Install the Debian packages rsp builds against, only those that are missing.
# Idempotent and quick (one dpkg-query) when everything is already there.
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config
      liblcm-dev liblcm-bin libeigen3-dev coinor-libipopt-dev libsuitesparse-dev
      libosmesa6-dev libglu1-mesa-dev libpng-dev libglib2.0-dev libmujoco-dev
      liburdfdom-tools libompl-dev clang libclang-rt-14-dev gnuplot-nox
      iproute2 util-linux python3)  # ip + unshare: the private network namespaces of the
                                    # loopback tests, demo and bench; python3: test checks
missing=()
for p in "${pkgs[@]}"; do
  st=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$st" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "deps: installing ${missing[*]}"
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "deps: done"
