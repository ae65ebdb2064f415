#!/usr/bin/env bash
# The report in a browser: makes a small run and a small sweep, writes their reports, and opens
# them in headless Chromium through web/test/report_test.mjs (playwright-core), which checks the
# plots and 3D views drew, without console errors, and saves screenshots into OUT.
#   browser_test.sh COHANDLE NODE NODE_MODULES SOURCE_DIR OUT
set -euo pipefail
cohandle="$1" node="$2" node_modules="$3" source="$4" out="$5"
rm -rf "$out"
mkdir -p "$out"
cp "$source/tests/report/tiny.yaml" "$out/tiny.yaml"
cat >"$out/sizes.yaml" <<'YAML'
version: 1
name: sizes
pipeline: tiny.yaml
set: { tasks: [] }
grid:
  stages.cluster.plugin: [constrained-mean-shift, gmm]
  collection.count: [4, 8]
YAML
"$cohandle" run "$out/tiny.yaml" --out "$out/run" --quiet
"$cohandle" report "$out/run"
"$cohandle" sweep "$out/sizes.yaml" --out "$out/sweep" --jobs 2 --quiet
"$cohandle" report "$out/sweep"
# Run: two latency strips and the conditionals; before and after of two edits.
# Sweep: accuracy and time against collection size, and the conditionals of its first run.
exec "$node" "$source/web/test/report_test.mjs" --node-modules "$node_modules" \
  "$out/run/report.html:$out/run.png:3:4" \
  "$out/sweep/report.html:$out/sweep.png:3:0"
