#!/usr/bin/env bash
# Install what texgen needs to build, test and benchmark, from Debian's packages, when missing.
# Safe to run repeatedly; does nothing when everything is present.
set -euo pipefail

pkgs=(meson ninja-build pkg-config gcc g++ libcmocka-dev libbenchmark-dev libpng-dev libconfig-dev libtinyobjloader-dev
      clang-14 libfuzzer-14-dev llvm-14
      python3 python3-matplotlib qemu-user valgrind binutils man-db)

missing=()
for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "bootstrap: installing ${missing[*]}" >&2
SUDO=
[ "$(id -u)" -eq 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
echo "bootstrap: apt-get update" >&2
$SUDO apt-get update -q
# apt-get prints a line per package it unpacks and sets up: progress, never minutes of silence
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
