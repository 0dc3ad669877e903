#!/usr/bin/env bash
# Installs everything swarm needs to build, test and plot on Debian 12 (bookworm). Idempotent.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libbox2d-dev libeigen3-dev libspdlog-dev libtinyxml2-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev googletest libbenchmark-dev
  python3-matplotlib procps
)
as_root=()
if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update
"${as_root[@]}" apt-get install -y --no-install-recommends "${packages[@]}"
