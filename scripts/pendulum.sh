#!/usr/bin/env bash
# The main job: set up (scripts/setup.sh), then reproduce the pendulum study of section 4.2 at its
# small default size (OLSPI, OKLSPI, AOLSPI with and without extrapolation, AOLSPI with Babel;
# 10 runs of 150 trials, about half a minute on 2 cores). Prints the summary table and where the figures are.
#
#   bash scripts/pendulum.sh                 # small default into results/pendulum
#   bash scripts/pendulum.sh --full          # the paper's 90 runs x 300 trials (hours on 2 cores)
#   bash scripts/pendulum.sh --runs 8 --out results/pendulum-8
#
# Extra arguments go to `lspi study pendulum`. A second run with the same --out reuses the finished
# runs (an interrupted study continues where it stopped).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

out="results/pendulum"
for arg in "$@"; do
  case "$arg" in --out|--out=*) out="" ;; esac
done
# `python3 -m lspi` is the `lspi` console script, without depending on PATH (or pyenv's rehash).
if [ -n "$out" ]; then
  python3 -m lspi study pendulum --out "$out" "$@"
else
  python3 -m lspi study pendulum "$@"
fi
