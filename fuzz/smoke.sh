#!/usr/bin/env bash
# A short run of every fuzz target (CI runs this; longer runs: raise SECONDS_EACH).
# Starts from the committed seeds in fuzz/seeds/<target> (valid files of
# every format, .hwv volumes, scene files); new corpus entries go to a
# temporary directory, crashes to fuzz/artifacts/<target>/ and fail the run.
# Stable toolchain: no sanitizer (-s none); the core forbids unsafe code.
# Overflow checks are on (Cargo.toml's release profile), and no single
# allocation of the budget target (readers held to 64 MiB) may exceed
# 256 MiB (-malloc_limit_mb). An input that takes over 10 s fails the run
# at once (libFuzzer's default waits 20 minutes). CI's run starts from a
# fixed seed (FUZZ_SEED, default 1) so that a failure there can be replayed;
# FUZZ_SEED=0 lets libFuzzer pick one from the clock.
set -euo pipefail
cd "$(dirname "$0")"
secs=${SECONDS_EACH:-15}
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked --quiet
cargo fuzz build -s none -O
# The budget target may allocate no single block beyond 4x its budget.
limit() { [ "$1" = budget ] && echo "-malloc_limit_mb=256" || true; }
for t in files hwv scene render budget; do
  corpus=$(mktemp -d)
  log="$corpus.log"
  rc=0
  cargo fuzz run -s none -O "$t" "$corpus" "seeds/$t" -- \
    -max_total_time="$secs" -timeout=10 -seed="${FUZZ_SEED:-1}" -rss_limit_mb=2048 $(limit "$t") >"$log" 2>&1 || rc=$?
  echo "$t: $(grep -E '^#[0-9]+.*DONE' "$log" | tail -1)"
  if [ "$rc" -ne 0 ]; then
    tail -40 "$log"
    echo "fuzz target $t failed (rc $rc); the input is in fuzz/artifacts/$t/"
    exit 1
  fi
  rm -rf "$corpus" "$log"
done
