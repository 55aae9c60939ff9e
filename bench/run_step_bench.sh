#!/usr/bin/env bash
# The step benchmark of bench/README.md. usage: bench/run_step_bench.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
"$B/sprout" script bench/step_bench.lua 11 10 22
