#!/usr/bin/env bash
# Fetches the Stanford bunny of scenes/bunny.json from a Debian package into
# meshes/ (not committed: the file stays under its package's licence):
#   meshes/bunny.obj   69,666 triangles (glmark2-data, models/bunny.obj)
# The other files of meshes/ are made by C tools (tools/make_checker.c,
# tools/make_million.c); `make meshes` prepares all of them.
# Usage: scripts/fetch-meshes.sh [dir]   (default: meshes)
set -euo pipefail
dir=${1:-meshes}
mkdir -p "$dir"
if [ -s "$dir/bunny.obj" ]; then exit 0; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# As root, apt would warn that its sandbox user cannot write into $work.
sandbox=(); [ "$(id -u)" = 0 ] && sandbox=(-o APT::Sandbox::User=root)
(cd "$work" && apt-get download "${sandbox[@]}" glmark2-data >/dev/null)
dpkg-deb -x "$work"/glmark2-data_*.deb "$work/x"
src=$(find "$work/x" -name bunny.obj | head -n 1)
if [ -z "$src" ]; then
  echo "fetch-meshes: glmark2-data has no bunny.obj" >&2
  exit 1
fi
cp "$src" "$dir/bunny.obj.tmp"
mv "$dir/bunny.obj.tmp" "$dir/bunny.obj"
echo "fetch-meshes: $dir/bunny.obj ($(grep -c '^f ' "$dir/bunny.obj") faces)"
