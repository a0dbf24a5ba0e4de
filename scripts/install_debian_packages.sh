#!/usr/bin/env bash
# Install the Debian packages MIRA needs (idempotent: does nothing when all are present).
# As root it installs them; otherwise it prints the exact command to run.
set -euo pipefail
PACKAGES=(espeak-ng sox libosmesa6 ffmpeg docker-compose pocketsphinx-testdata assimp-testmodels chromium)
# npm installs three.js for the web client; a Node.js that brings its own npm (e.g. nodesource) is fine.
command -v npm >/dev/null || PACKAGES+=(nodejs npm)

missing=()
for package in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
command="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  # Not ours to install: say exactly what is missing and go on (`mira doctor` reports it too).
  echo "MIRA needs Debian packages: ${missing[*]}" >&2
  echo "run: sudo apt-get update && sudo $command" >&2
  exit 0
fi
echo "installing Debian packages: ${missing[*]}"
DEBIAN_FRONTEND=noninteractive apt-get update -qq
DEBIAN_FRONTEND=noninteractive $command -qq
