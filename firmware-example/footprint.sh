#!/usr/bin/env bash
# Scenes (a) and (c) each built alone as an application would ship them:
# size profile (opt-level "s"), defmt logging only (no text formatting).
# Then the magnified frame alone (its RAM, flash and 10 frames/s).
# Runs each under QEMU, decodes its defmt log, checks the frame's checksum
# against expected.txt (the host's bytes), and the budgets: flash (vectors +
# .text + .rodata, the compressed volume included) <= 128 KiB, renderer RAM
# (tables + work buffers + stack high-water mark) <= 64 KiB for (a), and
# (a)'s instructions per frame against a regression budget.
# Needs defmt-print (cargo install defmt-print) and llvm-size (rustup
# component add llvm-tools).
set -euo pipefail
cd "$(dirname "$0")"
size=$(find "$(rustc --print sysroot)" -name llvm-size -type f | head -1)
[ -x "$size" ] || { echo "llvm-size not found: rustup component add llvm-tools"; exit 1; }
# measure PROFILE FEATURE PATTERN FILE: builds and runs the firmware with
# FEATURE alone, checks the checksum of its log line matching PATTERN
# against FILE (the host's bytes), and sets flash, bytes (tables + work
# buffers), stack and instr.
measure() {
  local prof=$1 feature=$2 pattern=$3 file=$4
  cargo build -q --profile "$prof" --no-default-features --features "$feature"
  local elf=target/thumbv7em-none-eabihf/$prof/hisplat-firmware
  rm -f defmt.log
  cargo run -q --profile "$prof" --no-default-features --features "$feature" >/dev/null
  local log line sum elems
  log=$(defmt-print -e "$elf" < defmt.log)
  line=$(grep "INFO  $pattern" <<<"$log")
  sum=$(grep -oE "fnv1a [0-9a-f]{8}" <<<"$line")
  grep -q "^$pattern.*$sum " "$file" || { echo "$pattern: $sum is not the host's ($file)"; exit 1; }
  flash=$("$size" -A "$elf" | awk '$1==".vector_table"||$1==".text"||$1==".rodata"{t+=$2} END{print t}')
  elems=$(grep -oE "tables [0-9]+ \+ work [0-9]+" <<<"$log" | awk '{print $2 + $5}')
  bytes=$((elems * 4))
  stack=$(grep -oE "stack high-water [0-9]+" <<<"$line" | awk '{print $3}')
  instr=$(grep -oE "[0-9]+ instructions" <<<"$line" | awk '{print $1}')
}
printf "| scene | flash (bytes) | tables + work (bytes) | stack high-water (bytes) | renderer RAM (bytes) | instructions per frame |\n|---|---|---|---|---|---|\n"
for s in a c; do
  measure small "scene-$s" "scene $s " expected.txt
  echo "| $s | $flash | $bytes | $stack | $((bytes + stack)) | $instr |"
  [ "$flash" -le 131072 ] || { echo "scene $s: flash $flash > 128 KiB"; exit 1; }
  if [ "$s" = a ] && [ $((bytes + stack)) -gt 65536 ]; then
    echo "scene a: renderer RAM $((bytes + stack)) > 64 KiB"; exit 1
  fi
  # Instruction counts under -icount are deterministic: a regression guard
  # (10 % above the 75.5 M measured at opt-level "s"; README, "Measured").
  if [ "$s" = a ] && [ "$instr" -gt 83000000 ]; then
    echo "scene a: $instr instructions per frame > 83 M"; exit 1
  fi
done

# The magnified frame alone (`scene-m`): the host's bytes (knobs.txt) and
# its renderer RAM within 64 KiB in both profiles; its flash within 128 KiB
# at opt-level "s", and at opt-level 3, as it runs at 10 frames/s, its
# instructions within 13.44 M (10 frames/s at 168 MHz, CPI 1.25).
for prof in small release; do
  measure "$prof" scene-m "knob .*magnified" knobs.txt
  echo "| magnified ($prof) | $flash | $bytes | $stack | $((bytes + stack)) | $instr |"
  [ $((bytes + stack)) -le 65536 ] || { echo "magnified frame: renderer RAM $((bytes + stack)) > 64 KiB"; exit 1; }
  if [ "$prof" = small ]; then
    [ "$flash" -le 131072 ] || { echo "magnified frame: flash $flash > 128 KiB"; exit 1; }
  else
    [ "$instr" -le 13440000 ] || { echo "magnified frame: $instr instructions > 13.44 M (10 frames/s)"; exit 1; }
  fi
done
