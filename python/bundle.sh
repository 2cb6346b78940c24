#!/usr/bin/env bash
# Copies the example run files and what they link to into the package (python/gaitopt/share/),
# keeping the repository's layout so that their relative links (`../results/...`,
# `../data/...`) hold inside the installed package too. `make wheel` and `make python-test` run
# it; the copies are not committed (.gitignore).
set -euo pipefail
cd "$(dirname "$0")/.."
share=python/gaitopt/share
rm -rf "$share"
mkdir -p "$share/experiments" "$share/results/fit"
cp experiments/*.json "$share/experiments/"
cp -r data "$share/data"
cp results/fit/fit.json "$share/results/fit/"
for f in results/calibration/*/kuo.json results/calibration/*/hip_spring.json; do
    mkdir -p "$share/$(dirname "$f")"
    cp "$f" "$share/$f"
done
