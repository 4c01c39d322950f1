#!/usr/bin/env bash
# The main job: one full mission of the paper's setting — scenario A, 4
# drones, k = 2, adaptive assignment — stored in the embedded database, then
# the list of stored missions.
set -euo pipefail
build=${1:-build}
bin="$build/bin"
"$bin/simcov" run --scenario scenarios/a.yaml --drones 4 --k 2 --variant AD --seed 1
"$bin/simcov" missions list --limit 5
