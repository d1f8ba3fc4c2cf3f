#!/usr/bin/env bash
# Installs MuJoCo (Debian's libmujoco-dev) for examples/hosts/mujoco_crash and its tests, unless its
# header and library are already there; running it again changes nothing. Uses sudo when not root.
# Usage: bash tests/hosts/install_mujoco.sh
set -euo pipefail

have_mujoco() {
  [ -f /usr/include/mujoco/mujoco.h ] && compgen -G '/usr/lib/*/libmujoco.so' >/dev/null
}

if have_mujoco; then
  echo "MuJoCo is installed: $(dpkg-query -W -f='${Package} ${Version}' libmujoco-dev 2>/dev/null || echo 'found')"
  exit 0
fi
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
echo "installing: libmujoco-dev"
$sudo_cmd apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq libmujoco-dev
have_mujoco || { echo "libmujoco-dev installed but MuJoCo's header or library is missing" >&2; exit 1; }
echo "MuJoCo is installed: $(dpkg-query -W -f='${Package} ${Version}' libmujoco-dev)"
