#!/usr/bin/env bash
# Set up, build, and run the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# ctest runs tests in parallel: OpenMP threads that spin while they wait would then stall
# each other (measured: one test 60 s alone, 180-250 s beside others). Sleep instead.
export OMP_WAIT_POLICY=passive
ctest --preset release -j "$(nproc)"
