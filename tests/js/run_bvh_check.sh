#!/bin/sh
# SPDX-License-Identifier: MIT
# CTest driver for the three.js cross-check of Kiip's BVH writer. Writes BVH files and their
# expected world positions with bvh_js_fixture, checks each with bvh_check.mjs, then checks
# that a tampered expectation is caught. Exit 77 (skipped) without node or three.js.
#   run_bvh_check.sh FIXTURE JS_DIR WORK_DIR TOLERANCE [IN.bvh ... | --retarget]
set -u
fixture=$1 js_dir=$2 work=$3 tolerance=$4
shift 4
if ! command -v node >/dev/null 2>&1; then
  echo "skipped: node is not installed"
  exit 77
fi
if [ ! -f "$js_dir/node_modules/three/examples/jsm/loaders/BVHLoader.js" ]; then
  echo "skipped: three.js is not installed; run: npm ci --prefix $js_dir"
  exit 77
fi
for input in "$@"; do
  case "$input" in --*) continue ;; esac  # a fixture option, not a file
  if [ ! -f "$input" ]; then
    echo "skipped: $input is absent"
    exit 77
  fi
done
rm -rf "$work" && mkdir -p "$work" || exit 1
"$fixture" "$work" "$@" || exit 1
status=0
for bvh in "$work"/*.bvh; do
  node "$js_dir/bvh_check.mjs" "$bvh" "${bvh%.bvh}.csv" "$tolerance" || status=1
done
[ "$status" -eq 0 ] || exit 1
# The check must be able to fail: move one expected point by 100 tolerances.
first=$(ls "$work"/*.bvh | head -n 1)
awk -F, -v d="$tolerance" 'BEGIN { OFS = "," } NR == 3 { $3 = $3 + 100 * d } { print }' \
  "${first%.bvh}.csv" > "$work/tampered.csv" || exit 1
if node "$js_dir/bvh_check.mjs" "$first" "$work/tampered.csv" "$tolerance" >/dev/null 2>&1; then
  echo "bvh_check.mjs accepted a tampered expectation: the check cannot fail"
  exit 1
fi
echo "ok: a tampered expectation is rejected"
