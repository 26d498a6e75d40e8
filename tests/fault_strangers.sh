#!/usr/bin/env bash
# Training data from anyone on the bus (issue 13, item 3). The controller learns only what a
# recorder committed and announced (a COMMITTED event with the demo id, the sample count and the
# recorder's instance id, before the samples), within plausible values and a learning rate:
#  1. samples of a demonstration no recorder announced are refused (rejected_uncommitted), not learned;
#  2. an announced sample with a hand velocity of (999, -999) m/s is refused (rejected_too_fast);
#  3. a flood of 20 000 unannounced samples leaves the model as it was, and a genuine demonstration
#     imported right after it (ilogmr-recorder import: COMMITTED + samples) is learned;
#  4. an announced demonstration published far faster than --max-learn-rate is learned at most at
#     that rate (2 s of it at once), the rest refused and counted (rejected_rate).
# LCM has no authentication: this keeps out mistakes and casual strangers, not an attacker who
# copies the recorder's messages. Every wait has a ceiling of 60 s (a hung process), not a guess.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_strangers 7861
db=$T/demos.db
make_store "$db" 1,2,3,4 2 61

start_bg ctl "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce
CTL=$LAST_PID
status=$(lcmf wait --url "$URL" --cond "demos == 8" --timeout 60) || fail "the controller did not load the store"
S0=$(echo "$status" | "$ILOGMR_PYTHON" -c 'import json,sys; print(json.load(sys.stdin)["store_size"])')
echo "  model: $S0 samples of 8 demonstrations"
field() { "$ILOGMR_PYTHON" -c 'import json,sys; print(json.loads(sys.argv[1]).get(sys.argv[2], -1))' "$1" "$2"; }

# 1. Ten samples of a demonstration that never began, nor was committed.
lcmf samples --url "$URL" --demo-id 5000 --count 10 --n 10 >/dev/null
status=$(lcmf wait --url "$URL" --cond "store_size != $S0 or locals().get('rejected_uncommitted', 0) >= 1" \
  --timeout 60) || fail "1: the controller neither learned nor refused the unannounced samples"
[[ $(field "$status" store_size) -eq $S0 ]] ||
  fail "1: the controller learned samples of a demonstration no recorder committed: store_size $S0 -> $(field "$status" store_size)"
echo "  1. 10 unannounced samples: store_size $S0 (unchanged), rejected_uncommitted $(field "$status" rejected_uncommitted)"

# 2. One announced sample (a stranger imitating the recorder) with a plausible state and a velocity
#    of (999, -999) m/s.
lcmf samples --url "$URL" --demo-id 5001 --count 1 --n 1 --velocity 999,-999 --announce --source 1234 >/dev/null
status=$(lcmf wait --url "$URL" --cond "store_size != $S0 or locals().get('rejected_too_fast', 0) >= 1" \
  --timeout 60) || fail "2: the controller neither learned nor refused the fast sample"
[[ $(field "$status" store_size) -eq $S0 ]] || fail "2: the controller learned a sample of 1413 m/s"
echo "  2. a sample of (999, -999) m/s: refused (rejected_too_fast $(field "$status" rejected_too_fast))"

# 3. A flood of valid-looking samples nobody announced, then a genuine demonstration.
flood=$(lcmf samples --url "$URL" --demo-id 6000 --count 100 --n 20000 --new-id-every-count --spread 0.001)
status=$(lcmf wait --url "$URL" --cond "locals().get('rejected_uncommitted', 0) >= 1000" --timeout 60) ||
  fail "3: the flood was not refused"
[[ $(field "$status" store_size) -eq $S0 ]] || fail "3: the flood was learned: store_size $(field "$status" store_size)"
"$BIN/ilogmr-teacher" --plan "$T/one.csv" --tasks 1 --demos-per-task 1 --seed 62 >/dev/null
"$BIN/ilogmr-recorder" --url "$URL" --store "$db" import --csv "$T/one.csv" >"$T/import.log" 2>&1 ||
  fail "3: the import failed"
status=$(lcmf wait --url "$URL" --cond "demos == 9" --timeout 60) ||
  fail "3: a genuine demonstration imported after the flood was not learned within 60 s"
echo "  3. flood $flood: refused (rejected_uncommitted $(field "$status" rejected_uncommitted));" \
  "a genuine demonstration after it learned: store_size $S0 -> $(field "$status" store_size), 9 demonstrations"
stop_pid "$CTL" TERM || fail "the controller did not exit 0"

# 4. The learning rate: an announced demonstration of 20 000 samples published as fast as possible
#    to a controller learning at most 1000 samples/s (2000 at once).
start_bg ctl_rate "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode idle --max-learn-rate 1000
CTL=$LAST_PID
status=$(lcmf wait --url "$URL" --cond "demos == 9" --timeout 60) || fail "4: the controller did not start"
S1=$(field "$status" store_size)
pub=$(lcmf samples --url "$URL" --demo-id 7000 --count 20000 --n 20000 --spread 0.001 --announce --source 99)
secs=$(field "$pub" seconds)
status=$(lcmf wait --url "$URL" --cond "locals().get('rejected_rate', 0) >= 1000" --timeout 60) ||
  fail "4: samples beyond the learning rate were not refused"
sleep 1 # the learner inserts what it was given
status=$(lcmf wait --url "$URL" --cond "True" --timeout 60) || fail "4: no status"
learned=$(($(field "$status" store_size) - S1))
limit=$("$ILOGMR_PYTHON" -c "import math; print(int(2000 + 1000 * ($secs + 1.0)))")  # + 1 s of delivery
[[ $learned -le $limit ]] || fail "4: $learned samples learned in ${secs} s at --max-learn-rate 1000 (at most $limit)"
[[ $learned -ge 1000 ]] || fail "4: only $learned samples of an announced demonstration were learned"
echo "  4. 20000 announced samples in ${secs} s at --max-learn-rate 1000: $learned learned (<= $limit)," \
  "rejected_rate $(field "$status" rejected_rate)"
stop_pid "$CTL" TERM || fail "the controller did not exit 0"
echo "fault_strangers: OK"
