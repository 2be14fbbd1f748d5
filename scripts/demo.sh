#!/usr/bin/env bash
# The main job on the built-in hand and object: sets up, builds, runs. No display, GPU or network.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec build/app/geomatch demo "$@"
