#!/usr/bin/env bash
# Fuzzes one target of tests/fuzz/ (or all) for a bounded time with libFuzzer.
#
#   tools/fuzz.sh TARGET SECONDS        e.g. tools/fuzz.sh command_parser 600
#   tools/fuzz.sh all SECONDS           every target, one after the other
#   tools/fuzz.sh --list                the targets
#
# Builds build/fuzz (the `fuzz` preset: clang, -fsanitize=fuzzer,address,undefined) first
# unless --no-build; --build-dir DIR uses another tree (the `sanitizers` preset: build/sanitizers).
# The working corpus grows in DIR/fuzz-corpus/TARGET/ from the seeds in tests/fuzz/corpus/TARGET/
# (a later run goes on from there; copy inputs worth keeping into the seeds). An input that breaks
# a promise or crashes is written to DIR/fuzz-crashes/TARGET/ and the run fails: reproduce it with
# DIR/tests/fuzz/fuzz_TARGET FILE, fix the code, and add the input as a GoogleTest case in
# tests/fuzz/regression_test.cpp (and as a seed).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="$root/build/fuzz"
do_build=1
while (($#)); do
  case "$1" in
    --build-dir) build_dir="$(cd "$2" 2>/dev/null && pwd || echo "$2")"; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --list) ls "$root/tests/fuzz/corpus"; exit 0 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
if (($# != 2)) || ! [[ "$2" =~ ^[0-9]+$ ]]; then
  echo "usage: tools/fuzz.sh [--build-dir DIR] [--no-build] TARGET|all SECONDS" >&2
  echo "targets: $(ls "$root/tests/fuzz/corpus" | tr '\n' ' ')" >&2
  exit 2
fi
target="$1"
seconds="$2"
if [[ "$target" == all ]]; then
  targets=$(ls "$root/tests/fuzz/corpus")
else
  [[ -d "$root/tests/fuzz/corpus/$target" ]] || {
    echo "fuzz: unknown target '$target'; targets: $(ls "$root/tests/fuzz/corpus" | tr '\n' ' ')" >&2
    exit 2
  }
  targets="$target"
fi

if ((do_build)); then
  if [[ ! -f "$build_dir/build.ninja" ]]; then
    (cd "$root" && cmake --preset fuzz -B "$build_dir" >/dev/null)
  fi
  cmake --build "$build_dir" --target fuzz_targets
fi

# Longest input worth trying per target (a WebSocket message may have 64 KiB, +1 to exceed it).
max_len() {
  case "$1" in
    command_parser) echo 66000 ;;
    rest_request | program_json | config_loader) echo 16384 ;;
    *) echo 4096 ;;
  esac
}

status=0
for t in $targets; do
  exe="$build_dir/tests/fuzz/fuzz_$t"
  [[ -x "$exe" ]] || { echo "fuzz: $exe not built" >&2; exit 2; }
  corpus="$build_dir/fuzz-corpus/$t"
  crashes="$build_dir/fuzz-crashes/$t"
  mkdir -p "$corpus" "$crashes"
  dict=()
  [[ -f "$root/tests/fuzz/dict/$t.dict" ]] && dict=(-dict="$root/tests/fuzz/dict/$t.dict")
  log="$build_dir/fuzz-$t.log"
  started=$SECONDS
  set +e
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="$(max_len "$t")" \
    -print_final_stats=1 -artifact_prefix="$crashes/" "${dict[@]}" \
    "$corpus" "$root/tests/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  set -e
  elapsed=$((SECONDS - started > 0 ? SECONDS - started : 1))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2 || true)
  inputs=$(find "$corpus" -type f | wc -l)
  echo "fuzz $t: ${runs:-0} executions in ${elapsed} s ($(( ${runs:-0} / elapsed ))/s), coverage ${cov:-?} edges, working corpus $inputs inputs"
  if ((rc != 0)); then
    status=1
    echo "fuzz $t: FAILED (exit $rc); the input is in $crashes/, the log in $log:" >&2
    grep -E 'krhr fuzz:|ERROR: |SUMMARY: |runtime error|Assertion|Test unit written' "$log" | head -20 >&2 || true
  fi
done
exit $status
