#!/usr/bin/env bash
# Installs what the Octave host tests need on Debian (octave-cli and mkoctfile: packages octave
# and liboctave-dev) when they are missing; does nothing when both are present.
# Usage: bash tests/hosts/install_octave.sh
set -euo pipefail
if command -v octave-cli >/dev/null 2>&1 && command -v mkoctfile >/dev/null 2>&1; then
  echo "octave and mkoctfile present"
  exit 0
fi
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
$sudo_cmd apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq octave liboctave-dev
