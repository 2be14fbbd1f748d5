#!/usr/bin/env bash
# The main job on the built-in hand and object: sets up, builds, runs. No display, GPU or network.
set -euo pipefail
cd "$(dirname "$0")/.."
# Only what the main job runs: the CLI and geomatch-learn (not the tests, benchmarks or inspector).
BUILD_TARGET="geomatch geomatch-learn" bash scripts/build.sh
exec build/app/geomatch demo "$@"
