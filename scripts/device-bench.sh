#!/usr/bin/env bash
# The GPU backend on a machine with a GPU, from a fresh checkout: build,
# the GPU parity tests, the step benchmark at about 30k, 300k and 1M
# particles (the seed's tank at 15, 32 and 48 particles across the depth),
# and the seed's f = 0.57 Hz case at 15 across through its whole window
# (5 s at rest, 2 ramp periods, 20 periods: assets/grotle-f057.toml).
# Every figure goes to one file, $OUT/figures.txt (OUT defaults to
# ./device-out). Budget: about 8 minutes on one H100; each stage has its own
# time limit, so a slow stage is cut and said, not the whole script.
#
# Without a hardware adapter it runs on lavapipe (SLOSH_ADAPTER=llvmpipe):
# the same checks, slowly, with the long run cut by its limit.
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-device-out}
mkdir -p "$OUT"
F="$OUT/figures.txt"
: > "$F"
say() { echo "$*" | tee -a "$F"; }
stage() { # name, seconds, command...
    local name=$1 limit=$2
    shift 2
    local t0=$SECONDS
    timeout "$limit" "$@" > "$OUT/$name.log" 2>&1
    local rc=$?
    say "== $name: exit $rc in $((SECONDS - t0)) s (limit $limit s)"
    return 0
}

say "date: $(date -u +%FT%TZ)"
say "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | sed 's/^/gpu: /' | tee -a "$F"

stage build 300 cargo build --release -p slosh-cli
BIN=${CARGO_TARGET_DIR:-target}/release/slosh
$BIN run --list-adapters 2>/dev/null | sed 's/^/adapter: /' | tee -a "$F"

stage parity 300 env SLOSH_REQUIRE_GPU=1 cargo test --release -p slosh-gpu -- --nocapture
grep -E "relative error|steps to t|test result|still box|sloshing box|list from|wall load|panicked" "$OUT/parity.log" | sed 's/^/parity: /' >> "$F"

# On a software adapter (lavapipe) a GPU step at 30k particles takes
# seconds: a few steps only, so that the stages finish.
STEPS=${STEPS:-50}
if ! $BIN run --list-adapters 2>/dev/null | grep -qv software; then
    STEPS=${STEPS_SOFTWARE:-3}
    say "note: no hardware adapter; $STEPS steps per benchmark on the software one"
fi
for n in 15 32 48; do
    stage "bench-$n" 120 $BIN bench step --backend gpu --particles-across-depth "$n" --steps "$STEPS"
    grep -E "^step|ms per evaluation" "$OUT/bench-$n.log" | sed "s/^/bench $n across: /" >> "$F"
done
stage bench-cpu-15 120 $BIN bench step --backend cpu --particles-across-depth 15 --steps 5
grep -E "^step:" "$OUT/bench-cpu-15.log" | sed 's/^/bench 15 across: /' >> "$F"

stage f057-15 240 $BIN run assets/grotle-f057.toml --backend gpu -o "$OUT/f057-15" --force --progress log
tail -n 3 "$OUT/f057-15.log" | sed 's/^/f057-15: /' >> "$F"
grep -E '"status"|"t"|"wall_s"|"particle_steps_per_s"|"penetration_share"' "$OUT/f057-15/run.json" 2>/dev/null | sed 's/^/f057-15: /' >> "$F"
say "figures: $F"
