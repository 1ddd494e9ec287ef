#!/usr/bin/env bash
# System libraries that delvor's optional parts need on a bare Debian/Ubuntu machine (run as root).
#
#   off-screen pictures (pyvista / VTK wheel): VTK tries X first, then falls back to EGL with Mesa's
#     software rasteriser (llvmpipe): libegl1 + libegl-mesa0 + libgbm1 + libgl1-mesa-dri (swrast_dri.so);
#     libosmesa6 serves VTK builds that render through OSMesa instead.
#   the gmsh wheel (used by the tests to read .msh files back) links libGL, libGLU and a few X libraries
#     even when no window is opened.
#   OCP (build123d / CadQuery) links libGL and libX11-family libraries too.
set -euo pipefail

packages=(
  libegl1 libegl-mesa0 libgbm1 libgl1 libgl1-mesa-dri libglx-mesa0 libosmesa6
  libglu1-mesa libx11-6 libxext6 libxrender1 libxcursor1 libxfixes3 libxft2 libxinerama1 libxt6
  libfontconfig1 libgomp1
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "system_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "system_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
