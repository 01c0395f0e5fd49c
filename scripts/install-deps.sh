#!/usr/bin/env bash
# Installs exactly what fgacc needs and is missing; safe to run again.
# Debian packages with apt-get, Python packages with pip for the machine's python3.
set -euo pipefail

DEB_PKGS=(verilator yosys z3 libeigen3-dev libgtest-dev cmake g++ make gtkwave)
# name:import-module:version-spec
PY_PKGS=("matplotlib:matplotlib:" "softfloatpy:softfloatpy:" "gtsam:gtsam:==4.3.0")

SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${DEB_PKGS[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: apt-get install ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

PY=${PYTHON:-python3}
for entry in "${PY_PKGS[@]}"; do
  IFS=: read -r name module spec <<<"$entry"
  if ! "$PY" -c "import $module" >/dev/null 2>&1; then
    echo "install-deps: pip install $name$spec"
    # Optional packages: a failed wheel is reported, not fatal (benches skip without them).
    "$PY" -m pip install -q "$name$spec" || echo "install-deps: WARNING: pip could not install $name"
  fi
done
mkdir -p build
touch build/.deps-ok
