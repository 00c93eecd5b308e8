#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs what is missing, builds, and runs the
# default rig scene end to end. Outputs go to out/ (printed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset host
cmake --build --preset host -j "$(nproc)" --target cilium # the tool only, not the tests
build/host/host/cilium drive --port mock scenes/rig.json --periods 2 --out out/drive
