#!/usr/bin/env bash
# Scene (a) with its speed-for-accuracy knobs turned (`scenes::knobs`), on
# the device: runs the firmware built with `knobs` under QEMU, checks every
# frame against the host's (knobs.txt, which tests/firmware.rs renders too)
# and prints instructions per frame and the frame rate they imply at
# 168 MHz and an assumed CPI of 1.25 (README, "Measured"). The accuracy
# column comes from the host: `cargo test --release --test firmware knob --
# --nocapture` prints each knob's mean error against its f64 reference.
set -euo pipefail
cd "$(dirname "$0")"
out=$(cargo run -q --release --no-default-features --features knobs,text)
grep '^knob' <<<"$out" | sed 's/ instructions .*//' | diff - knobs.txt \
  || { echo "knob frames differ from the host's (knobs.txt)"; exit 1; }
printf "| scene (a) with | instructions per frame | frames/s at 168 MHz, CPI 1.25 |\n|---|---|---|\n"
grep '^knob' <<<"$out" | sed -E 's/^knob (.*): fnv1a .* instructions ([0-9]+)$/\1\t\2/' \
  | awk -F'\t' '{printf "| %s | %d | %.2f |\n", $1, $2, 168e6 / (1.25 * $2)}'
