#!/usr/bin/env bash
# Runs every fuzz target for RUNS executions (default 100 000), seeded from the fixtures:
#   bash fuzz/run.sh [RUNS]        (needs nightly and `cargo install cargo-fuzz`)
# A crash is saved under fuzz/artifacts/<target>/; add it to host-cli/tests/robust_inputs.rs.
set -euo pipefail
cd "$(dirname "$0")"
runs="${1:-100000}"
mkdir -p corpus/{c3d,trc,csv,wire_device,wire_model,engine}
# Short recordings of the fixtures' rigs (small seeds run fast), and the headers of a quadruped
# generated as the fixture is (fixtures/ holds it as TRC and C3D only).
fbm=(cargo run --quiet --release --manifest-path ../Cargo.toml -p fbm --)
for f in c3d trc csv; do
  "${fbm[@]}" synth --rig arm --frames 40 --seed 1 -o "corpus/$f/arm.$f" --truth corpus/arm.truth.json -q
  "${fbm[@]}" synth --rig quadruped --frames 800 --rate 100 --noise 1 --gaps 0.10 --soft 2 --seed 22 --up z -o "corpus/quadruped.$f" -q
  head -c 3000 "corpus/quadruped.$f" > "corpus/$f/quadruped-head.$f"
  rm "corpus/quadruped.$f"
done
head -c 4000 ../fixtures/arm.trc > corpus/engine/arm-bytes
for t in c3d trc csv wire_device wire_model engine; do
  echo "== $t"
  cargo +nightly fuzz run "$t" "corpus/$t" -- -runs="$runs" -max_len=65536 -rss_limit_mb=2048 -timeout=10 2>&1 \
    | grep -E "^#[0-9]+.*DONE|Done [0-9]+ runs|ERROR|SUMMARY|panicked" || true
done
