#!/usr/bin/env bash
# Installs the Debian packages tessera needs when they are missing.
#   demo: Mesa EGL + llvmpipe (the software renderer) and python3-venv
#   test: the above, plus glslangValidator (shader validation), Xvfb (viewer tests), chromium (report test)
#         and Mesa's Vulkan drivers (lavapipe: the image tests also run on zink, GL on Vulkan)
# Uses sudo when not root; says clearly what to install when neither is possible.
set -euo pipefail
purpose=${1:-demo}

packages=(libegl1 libegl-mesa0 libgl1-mesa-dri libglx-mesa0)
if ! python3 -c 'import ensurepip, venv' >/dev/null 2>&1; then
  packages+=(python3-venv)
fi
if [ "$purpose" = test ]; then
  packages+=(glslang-tools xvfb xauth chromium mesa-vulkan-drivers)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if ! command -v apt-get >/dev/null 2>&1; then
  echo "tessera: missing system packages ${missing[*]} and no apt-get here; install their equivalents (Mesa EGL with llvmpipe) by hand" >&2
  exit 2
fi
if [ "$(id -u)" -eq 0 ]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "tessera: missing Debian packages ${missing[*]}; run as root: apt-get install ${missing[*]}" >&2
  exit 2
fi
echo "tessera: installing Debian packages: ${missing[*]}"
"${sudo[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
