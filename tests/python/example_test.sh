#!/usr/bin/env bash
# src/examples/python_velocity_field.py on a demonstrations CSV of the third demonstrator: writes a
# PNG (checked: its signature and a plausible size) and prints the prediction at the start.
# Environment: ILOGMR_PYTHON, ILOGMR_SOURCE, PYTHONPATH (the bindings of this build).
set -euo pipefail
tmp=$(mktemp -d /tmp/ilogmr-pyexample.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "python_example_test: FAIL: $*" >&2; exit 1; }
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tests/experiment_third_style_demos.py" --seed 7 --demos-per-task 2 --tasks 1,4 \
  --out "$tmp/demos.csv"
out=$("$ILOGMR_PYTHON" "$ILOGMR_SOURCE/src/examples/python_velocity_field.py" --csv "$tmp/demos.csv" \
  --out "$tmp/field.png" --grid 15) || fail "the example failed"
echo "  $out"
[[ $(head -c 8 "$tmp/field.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "not a PNG"
(($(stat -c %s "$tmp/field.png") > 20000)) || fail "a PNG of $(stat -c %s "$tmp/field.png") bytes: an empty plot?"
grep -q "15x15 predictions, [0-9]* samples" <<<"$out" || fail "unexpected output: $out"
echo "python_example_test: OK"
