#!/usr/bin/env bash
# The three ways a user tunes the simulated Husky, each scored live in lockstep on both
# routes, printed as the table of docs/sim.md:
#   1. gains tuned offline on `morse-like`, run with `ros2 evaluate --lockstep`;
#   2. the own-robot path: step-test CSV -> identify --model fopdt -> tune on the fit ->
#      ros2 evaluate --lockstep;
#   3. ros2 tune --lockstep on the simulator itself.
# Each live run gets a freshly started simulator, so every figure is reproducible.
#
# usage: examples/sim/own_robot_path.sh [--budget N] [--bin TUNER_HOST] [--dir DIR] [-- SIM OPTIONS]
#   --budget: ros2 tune's episodes (200; about 10-20 minutes on a loaded 2-core machine)
#   SIM OPTIONS go to husky_sim.py (e.g. --payload-kg 20 --friction 0.6): another Husky.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
budget=200
bin="$here/../../target/release/tuner-host"
dir=$(mktemp -d)
domain=${SIM_DOMAIN_ID:-185}
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) budget=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --dir) dir=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "error: unknown option $1 (see the usage in $0)" >&2; exit 2 ;;
  esac
done
sim_options=("$@")
[ -x "$bin" ] || { echo "error: no tuner-host at $bin (cargo build --release -p tuner-host --features ros2, or --bin)" >&2; exit 1; }
mkdir -p "$dir"
cd "$dir"
echo "working in $dir" >&2

sim_pid=
stop_sim() { if [ -n "$sim_pid" ]; then kill "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; sim_pid=; fi; }
trap stop_sim EXIT
start_sim() {
  stop_sim
  python3 "$here/husky_sim.py" --lockstep --domain-id "$domain" "${sim_options[@]}" >/dev/null 2>>sim.log &
  sim_pid=$!
}
# `ae_linear ae_angular` of one lockstep run of gains file $1 on route $2.
live_ae() {
  start_sim
  "$bin" ros2 evaluate --lockstep --gains "$1" --route "$2" --domain-id "$domain" 2>>evaluate.log |
    awk '/^route=/ { for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] } print v["ae_linear"], v["ae_angular"] }'
  stop_sim
}
row() {
  local tr te
  tr=$(live_ae "$2" train)
  te=$(live_ae "$2" test)
  printf '| %s | %s / %s | %s / %s |\n' "$1" ${tr% *} ${tr#* } ${te% *} ${te#* }
}

"$bin" --algorithm ep-plus --plant morse-like --emit morse.rs --out tune-morse --quiet
python3 "$here/husky_sim.py" --step-test step.csv "${sim_options[@]}" >&2
"$bin" identify --log step.csv --model fopdt --command velocity --out id.toml | tee identify.txt >&2
fit=$(awk '/^channel=/ { for (i = 1; i <= NF; i++) if ($i ~ /^fit_percent=/) { split($i, kv, "="); printf "%s%s %%", sep, kv[2]; sep=" / " } }' identify.txt)
"$bin" --algorithm ep-plus --plant fopdt --plant-config id.toml --emit identified.rs --out tune-identified --quiet
start_sim
started=$SECONDS
"$bin" ros2 tune --lockstep --budget "$budget" --domain-id "$domain" --emit live.rs --out tune-live --quiet 2>>tune.log
echo "ros2 tune --budget $budget: $((SECONDS - started)) s" >&2
stop_sim

echo "| path | AE train lin / ang | AE test lin / ang |"
echo "|---|---|---|"
row "gains tuned offline on \`morse-like\`" morse.rs
row "step test → \`identify --model fopdt\` (fit $fit) → \`--plant fopdt --plant-config\`" identified.rs
row "\`ros2 tune --lockstep --budget $budget\` on the simulator" live.rs
