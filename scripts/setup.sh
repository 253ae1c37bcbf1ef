#!/usr/bin/env bash
# Installs every Debian package rc5d-cpu needs to build, test and benchmark.
# Idempotent: when everything is already installed it only checks and exits.
set -euo pipefail

packages=(
    build-essential cmake pkg-config
    libtbb-dev libglm-dev libstb-dev libtinyobjloader-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    libosmesa6-dev libegl-dev libgl-dev libegl-mesa0 libhwy-dev libcli11-dev nlohmann-json3-dev libxxhash-dev
    libembree-dev
)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#packages[@]} packages are installed"
    exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
