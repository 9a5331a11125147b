#!/usr/bin/env bash
# Install everything fvkfem needs on a fresh Debian/Ubuntu machine (idempotent).
# 1. System libraries that the gmsh wheel links (GL/X), only when missing.
# 2. The package itself with its test extra and the fast direct solver when available.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
libs=(libglu1-mesa libxrender1 libxcursor1 libxft2 libxinerama1 libfontconfig1 libgl1
      libegl1 libegl-mesa0 libgl1-mesa-dri)  # the last three: headless pyvista (EGL)
missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for p in "${libs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
if (( ${#missing[@]} )); then
  echo "setup: installing system libraries for gmsh: ${missing[*]}"
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
python3 -m pip install -q --disable-pip-version-check -e "$here[test,fast]" \
  || python3 -m pip install -q --disable-pip-version-check -e "$here[test]"
command -v pyenv >/dev/null 2>&1 && pyenv rehash || true
python3 -c "import gmsh, skfem, meshio, pydantic" \
  || { echo "setup: the Python stack failed to import (see above)"; exit 1; }
command -v fvkfem >/dev/null 2>&1 \
  || echo "setup: note: the 'fvkfem' script is not on PATH; use 'python3 -m fvkfem' instead"
echo "setup: ok"
