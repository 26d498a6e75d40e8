#!/usr/bin/env bash
# ilogmr-sarcos end to end (quick, no peers): --help works, bad input is a clear error, and a
# --quick run writes sarcos.json and sarcos.md with every protocol in them. Exit 77 (skipped)
# when the SARCOS data folder is absent.
set -euo pipefail
bin=${ILOGMR_BIN:?}/ilogmr-sarcos
data=${ILOGMR_SARCOS_DIR:?}/sarcos_inv_test.csv.gz
python=${ILOGMR_PYTHON:-python3}
if [[ ! -f $data ]]; then echo "SKIP: SARCOS data not found at $data"; exit 77; fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

"$bin" --help > "$tmp/help"
for flag in --peers --num-neighbors --num-components --covariance-regularization --em-tolerance --em-max-iterations; do
  grep -q -- "$flag" "$tmp/help" || { echo "FAIL: --help lacks $flag"; exit 1; }
done
if "$bin" --reg 1e-3 --out "$tmp/bad" --no-plots 2> "$tmp/err"; then
  echo "FAIL: the old --reg was accepted"; exit 1
fi
if "$bin" --num-components 0 --out "$tmp/bad" --no-plots 2> "$tmp/err"; then
  echo "FAIL: --num-components 0 was accepted"; exit 1
fi
grep -q "Options::num_components" "$tmp/err" || { echo "FAIL: unclear error:"; cat "$tmp/err"; exit 1; }
printf '1,2,3\n' > "$tmp/bad.csv"
if "$bin" --data "$tmp/bad.csv" --out "$tmp/bad" --no-plots 2> "$tmp/err"; then
  echo "FAIL: a 3-column CSV was accepted"; exit 1
fi
grep -q "expected 28 columns" "$tmp/err" || { echo "FAIL: unclear error:"; cat "$tmp/err"; exit 1; }

"$bin" --data "$data" --out "$tmp/q" --quick --no-plots --covariance-regularization 2e-4 > "$tmp/stdout"
for f in sarcos.json sarcos.md; do [[ -s $tmp/q/$f ]] || { echo "FAIL: $f missing"; exit 1; }; done
grep -q "Protocol A" "$tmp/q/sarcos.md"
grep -q "Protocol C: scale (TIMING ONLY)" "$tmp/q/sarcos.md"
"$python" - "$tmp/q/sarcos.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["quick"] and d["rows"] == 4449, d["rows"]
assert d["covariance_regularization"] == 2e-4 and d["em_max_iterations"] == 50, d["covariance_regularization"]
cv = d["ilogmr_cv"][0]
assert cv["N"] == 200 and cv["M"] == 2 and cv["queries"] == 200 and cv["failures"] == 0, cv
# Local GMR beats predicting the training mean (nMSE ~1) on every joint, by far on average.
for err in (cv["nmse"], d["online"]["nmse"]):
    assert all(0 <= v < 0.8 for v in err) and sum(err) / 7 < 0.3, err
assert len(d["grid"]) == 4 and d["scale"]["timing_only"] and d["scale"]["samples"] == 2 * 4449
# The input groups' row: seven framings at the pair its own grid chose, every query answered, and
# its protocol C stream timed at both store sizes.
groups = [c for c in d["ilogmr_cv"] if c["label"] == "input groups"]
assert len(groups) == 1 and groups[0]["framings"] == 7 and groups[0]["failures"] == 0, groups
assert len(d["input_group_grid"]) == 4 and groups[0]["N"] == d["input_group_tuned"]["N"], d["input_group_tuned"]
assert all(0 <= v < 0.8 for v in groups[0]["nmse"]), groups[0]["nmse"]
sg = d["scale_input_groups"]
assert sg["framings"] == 7 and len(sg["checkpoints"]) == 2 and sg["failures"] == 1, sg  # row 0: empty store
print("sarcos_cli_test: ok")
PY
