#!/usr/bin/env bash
# Installs what the sweep tests and the design examples need into Debian's /usr/bin/python3 (numpy,
# scipy, dask.distributed: packages python3-numpy, python3-scipy, python3-distributed) when they
# are missing; does nothing when all three import. The Dask test (python/tests/test_dask.py) skips
# with a message without them.
# Usage: bash python/install_deps.sh
set -euo pipefail
if /usr/bin/python3 -c "import numpy, scipy, distributed" >/dev/null 2>&1; then
  echo "numpy, scipy and distributed present"
  exit 0
fi
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
$sudo_cmd apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq python3-numpy python3-scipy python3-distributed
