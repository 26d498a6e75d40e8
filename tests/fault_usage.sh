#!/usr/bin/env bash
# The controller's usage errors and start-up checks, as a process:
#  - every usage error exits 2 (a missing --config file, a misspelt key, a non-numeric value, an
#    unknown flag, a value out of range), with a message; --version prints the project's version
#    and exits 0; the same two for every program of the project (--version, an unknown flag);
#  - a URL with ttl=1 is warned about (its packets leave the host; LCM has no authentication),
#    ttl=0 is not;
#  - a --store that does not exist (a typo) exits 3 naming the path; with --allow-empty-store the
#    controller starts with no demonstrations.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_usage 7874
ctl=$BIN/ilogmr-controller

run() {  # <tag> <args...>: runs the controller (60 s ceiling); status in $RC, output in $T/<tag>.log
  local tag=$1
  shift
  RC=0
  timeout 60 "$ctl" "$@" >"$T/$tag.log" 2>&1 || RC=$?
}

printf 'rat = 200\n' >"$T/misspelt.toml"
printf 'rate = "fast"\n' >"$T/non_numeric.toml"
declare -A usage=(
  [missing_config]="--config $T/none.toml"
  [misspelt_key]="--config $T/misspelt.toml"
  [non_numeric_key]="--config $T/non_numeric.toml"
  [non_numeric_flag]="--rate abc"
  [unknown_flag]="--no-such-flag"
  [out_of_range]="--rate 0"
  [bad_mode]="--mode dance"
)
for tag in "${!usage[@]}"; do
  # shellcheck disable=SC2086 # the arguments are split on purpose
  run "$tag" ${usage[$tag]}
  [[ $RC -eq 2 ]] || fail "$tag (${usage[$tag]}): exit status $RC, expected 2: $(cat "$T/$tag.log")"
  [[ -s $T/$tag.log ]] || fail "$tag: no message"
  echo "  $tag: exit 2: $(head -1 "$T/$tag.log")"
done

version=$(sed -n 's/^project(ilogmr VERSION \([0-9.]*\).*/\1/p' "$ILOGMR_SOURCE/CMakeLists.txt")
run version --version
[[ $RC -eq 0 ]] || fail "--version: exit status $RC"
grep -qx "ilogmr-controller $version" "$T/version.log" || fail "--version does not print $version: $(cat "$T/version.log")"
echo "  --version: $(cat "$T/version.log")"

# Every program of the project: --version prints "<program> <version>" and exits 0; an unknown flag
# exits 2 with CLI11's message (not CLI11's own code 109).
programs=(ilogmr-controller ilogmr-sim ilogmr-sim-bench ilogmr-recorder ilogmr-teacher ilogmr-experiment
          ilogmr-rollout ilogmr-sarcos ilogmr-bench)
for prog in "${programs[@]}"; do
  RC=0
  timeout 60 "$BIN/$prog" --version >"$T/$prog.version.log" 2>&1 || RC=$?
  [[ $RC -eq 0 ]] || fail "$prog --version: exit status $RC: $(cat "$T/$prog.version.log")"
  grep -qx "$prog $version" "$T/$prog.version.log" || fail "$prog --version does not print '$prog $version': $(cat "$T/$prog.version.log")"
  RC=0
  timeout 60 "$BIN/$prog" --no-such-flag >"$T/$prog.flag.log" 2>&1 || RC=$?
  [[ $RC -eq 2 ]] || fail "$prog --no-such-flag: exit status $RC, expected 2: $(cat "$T/$prog.flag.log")"
  grep -q "not expected: --no-such-flag" "$T/$prog.flag.log" || fail "$prog --no-such-flag: not CLI11's message: $(cat "$T/$prog.flag.log")"
done
echo "  ${#programs[@]} programs: --version exits 0 with the version, an unknown flag exits 2 with CLI11's message"

# A typo in --store, on a ttl=1 URL: the warning, then exit 3 naming the path before LCM is opened.
typo=$T/demso.db
run ttl1 --url "udpm://239.255.76.67:7874?ttl=1" --store "$typo" --mode reproduce
[[ $RC -eq 3 ]] || fail "a missing store: exit status $RC, expected 3"
grep -qF "$typo: no such store" "$T/ttl1.log" || fail "the error does not name $typo: $(cat "$T/ttl1.log")"
grep -q "warning: .*ttl=1.*leave this host.*no authentication" "$T/ttl1.log" \
  || fail "no warning for ttl=1: $(cat "$T/ttl1.log")"
echo "  ttl=1: $(grep -m1 warning "$T/ttl1.log" | cut -c1-110)..."
echo "  missing store: exit 3: $(grep -m1 error "$T/ttl1.log" | sed 's/.*error: //' | cut -c1-110)..."
run ttl0 --url "$URL" --store "$typo"
[[ $RC -eq 3 ]] || fail "a missing store (ttl=0): exit status $RC, expected 3"
grep -q "warning:.*leave" "$T/ttl0.log" && fail "a warning for ttl=0: $(cat "$T/ttl0.log")"
echo "  ttl=0: no warning"

# --allow-empty-store: starts with no demonstrations (e.g. before the recorder created the store).
start_bg empty "$ctl" --url "$URL" --store "$typo" --allow-empty-store
pid=$LAST_PID
lcmf wait --url "$URL" --cond "demos == 0 and store_size == 0 and mode == 0" --timeout 60 >/dev/null \
  || fail "--allow-empty-store: the controller did not start empty"
stop_pid "$pid" TERM || fail "--allow-empty-store: no exit 0 on SIGTERM"
[[ ! -e $typo ]] || fail "the controller created $typo"
grep -q "note: no demonstration store at $typo" "$T/empty.log" || fail "no note about the missing store"
echo "fault_usage: OK (${#usage[@]} usage errors exit 2; --version; --version and a bad flag of ${#programs[@]} programs; ttl=1 warned; a missing store exits 3 unless --allow-empty-store)"
