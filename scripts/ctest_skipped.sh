#!/bin/sh
# Prints how many tests the last ctest run in BUILD skipped, and why:
#   N tests skipped:
#     Suite.Name: the reason given to GTEST_SKIP
# ctest counts a test as skipped when its output matches the test's
# SKIP_REGULAR_EXPRESSION (tests/CMakeLists.txt sets GoogleTest's
# "[  SKIPPED ]"); the reason is what GoogleTest printed after "Skipped".
# Exits 0 whatever it finds: the test targets keep ctest's own status.
set -eu
build="${1:-build}"
log="$build/Testing/Temporary/LastTest.log"
if [ ! -f "$log" ]; then
  echo "ctest_skipped.sh: no $log (has ctest run in $build?)" >&2
  exit 0
fi
awk '
  / Testing: / { name = $0; sub(/^[0-9]+\/[0-9]+ Testing: /, "", name); reason = ""; taking = 0; next }
  /^\[  SKIPPED \] / { taking = 0; next }
  taking { reason = reason (reason == "" ? "" : " ") $0; next }
  /: Skipped$/ { taking = 1; next }
  /^Skip regular expression found in output/ {
    skipped[++n] = name ": " (reason == "" ? "(no reason given)" : reason)
  }
  END {
    print n + 0 " test" (n == 1 ? "" : "s") " skipped" (n ? ":" : "")
    for (i = 1; i <= n; ++i) print "  " skipped[i]
  }
' "$log"
