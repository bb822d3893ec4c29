#!/bin/sh
# Runs the libFuzzer targets of fuzz/ (docs/reliability.md).
#   scripts/fuzz.sh --ci                 CI: every target, 60 s in total
#   scripts/fuzz.sh SECONDS [TARGET...]  each target SECONDS (default: all targets)
# Builds them first with clang (-fsanitize=fuzzer,address,undefined) in their
# own build folder ($FUZZ_BUILD, default build-fuzz). Corpora grow in
# $FUZZ_BUILD/fuzz/corpus/<target> (seeded from fuzz/seeds and graphs/);
# a crash, hang (timeout) or sanitizer report leaves its input in
# $FUZZ_BUILD/fuzz/artifacts/<target>/ and makes the script exit 1.
set -eu
cd "$(dirname "$0")/.."
root=$(pwd)
build=${FUZZ_BUILD:-build-fuzz}
jobs=${JOBS:-2}
all="fuzz_graph fuzz_wire_header fuzz_envelope fuzz_csv fuzz_serial fuzz_plugin_params
fuzz_monitor_request"
all=$(echo $all)
# The plugins of this build tree's registry: fuzz_graph validates graphs
# against them, fuzz_plugin_params runs each of them on parameter sets drawn
# from its input (serial_source among them, its core fuzz_serial's too).
plugins="file_source null_sink csv_sink mems_sim_source centering ar_kalman allan_sink
model_identifier combine resample pendulum_subtractor pendulum_plot serial_source"
plugins=$(echo $plugins)
# monitor: only its core, for fuzz_monitor_request (a monitor node serves
# on a port, which the parameter fuzzer should not open by the thousand).
folders="$plugins monitor"

if [ "${1:-}" = "--ci" ]; then
  seconds=12
  shift
else
  seconds=${1:-60}
  [ $# -gt 0 ] && shift
fi
targets=${*:-$all}

./scripts/setup.sh fuzz
only=$(echo "$folders" | tr ' ' '|')
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
link="-fsanitize=address,undefined"
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDRIFTFLOW_FUZZ=ON -DDRIFTFLOW_BUILD_TESTS=OFF -DDRIFTFLOW_BUILD_BENCH=OFF \
  "-DDRIFTFLOW_ONLY=^($only)\$" "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=$link" \
  "-DCMAKE_SHARED_LINKER_FLAGS=$link" "-DCMAKE_MODULE_LINKER_FLAGS=$link" >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j "$jobs" --target $targets $plugins

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=""
for target in $targets; do
  short=${target#fuzz_}
  corpus="$build/fuzz/corpus/$short"
  artifacts="$build/fuzz/artifacts/$short"
  mkdir -p "$corpus" "$artifacts"
  seeds="$root/fuzz/seeds/$short"
  extra=""
  [ "$short" = graph ] && extra="$root/graphs"
  log="$build/fuzz/$short.log"
  # -timeout: one input taking longer is a hang; -rss_limit_mb: a leak or
  # an allocation driven by the input is a failure too.
  # shellcheck disable=SC2086
  if "$build/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "$corpus" "$seeds" $extra >"$log" 2>&1; then
    status=ok
  else
    status=FAILED
    failed="$failed $target"
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "fuzz: $target $status: ${runs:-?} runs in ${seconds}s, $cov, corpus $(ls "$corpus" | wc -l) inputs"
  if [ "$status" = FAILED ]; then
    grep -E 'ERROR|SUMMARY|runtime error|Test unit written' "$log" | head -20 >&2 || true
    echo "fuzz: full log: $log" >&2
  fi
done
if [ -n "$failed" ]; then
  echo "fuzz: failed:$failed" >&2
  exit 1
fi
