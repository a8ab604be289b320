#!/usr/bin/env bash
# Fleet benchmarks (docs/fleet.md): wall time of `ros2 tune` on 1, 2 and 4 robots, and
# the fleet-robustness table (two Huskies that differ in payload). Minutes on live
# (simulated) robots: run by hand, not in CI.
#
#   scripts/fleet-bench.sh speed  [BUDGET] [lockstep|realtime]   # default 200 lockstep
#   scripts/fleet-bench.sh robust [BUDGET]                        # default 40
#
# BIN (default target/debug/tuner-host, built with --features ros2) is the binary;
# DOMAIN (default 230) the DDS domain; OUT (default runs/fleet-bench) the folder.
set -euo pipefail
BIN=${BIN:-target/debug/tuner-host}
DOMAIN=${DOMAIN:-230}
OUT=${OUT:-runs/fleet-bench}
mkdir -p "$OUT"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

# robots PLANT MODE NAME[:PLANT.toml]...: one `ros2 robot` per name.
robots() {
  local plant=$1 mode=$2; shift 2
  pids=()
  for spec in "$@"; do
    local ns=${spec%%:*} cfg=() lock=()
    [[ $spec == *:* ]] && cfg=(--plant-config "${spec#*:}")
    [[ $mode == lockstep ]] && lock=(--lockstep)
    "$BIN" ros2 robot --plant "$plant" "${cfg[@]}" "${lock[@]}" --domain-id "$DOMAIN" \
      --namespace "$ns" >/dev/null 2>&1 &
    pids+=($!)
  done
}

stop_robots() { cleanup; pids=(); }

# tune OUTDIR ROBOTS ARGS...: `ros2 tune` on the robots (comma list); prints wall seconds.
tune() {
  local dir=$1 list=$2; shift 2
  local start end
  start=$(date +%s.%N)
  "$BIN" ros2 tune --domain-id "$DOMAIN" --robots "$list" --out "$dir" --quiet \
    --abort-oscillation inf --abort-rms inf "$@" >"$dir.stdout" 2>"$dir.stderr"
  end=$(date +%s.%N)
  echo "$end - $start" | bc
}

case ${1:-speed} in
speed)
  budget=${2:-200} mode=${3:-lockstep}
  lock=(); [[ $mode == lockstep ]] && lock=(--lockstep)
  echo "robots,mode,budget,episodes,wall_s,dropped"
  for n in 1 2 4; do
    names=(); for ((i = 0; i < n; i++)); do names+=("/b$i"); done
    robots morse-like "$mode" "${names[@]}"
    list=$(IFS=,; echo "${names[*]}")
    dir="$OUT/speed-$mode-$n"
    rm -rf "$dir"
    wall=$(tune "$dir" "$list" --budget "$budget" "${lock[@]}")
    episodes=$(($(wc -l <"$dir/episodes.csv") - 1))
    dropped=$(grep -c "fleet: dropped" "$dir.stderr" || true)
    echo "$n,$mode,$budget,$episodes,$wall,$dropped"
    stop_robots
  done
  ;;
robust)
  budget=${2:-40}
  echo "mass_kg = 56.582" >"$OUT/empty.toml"
  echo "mass_kg = 116.582" >"$OUT/loaded.toml"
  spec=(/h0:"$OUT/empty.toml" /h1:"$OUT/loaded.toml")
  robots husky lockstep "${spec[@]}"
  common=(--lockstep --plant husky --budget "$budget")
  tune "$OUT/alone-h0" /h0 "${common[@]}" --emit "$OUT/alone-h0.rs" >/dev/null
  tune "$OUT/alone-h1" /h1 "${common[@]}" --emit "$OUT/alone-h1.rs" >/dev/null
  tune "$OUT/worst" /h0,/h1 "${common[@]}" --fleet worst --emit "$OUT/worst.rs" >/dev/null
  echo "gains,ae_h0_linear,ae_h0_angular,ae_h1_linear,ae_h1_angular"
  for g in alone-h0 alone-h1 worst; do
    lines=$("$BIN" ros2 evaluate --gains "$OUT/$g.rs" --lockstep --domain-id "$DOMAIN" \
      --robots /h0,/h1 --abort-oscillation inf --abort-rms inf 2>/dev/null \
      | sed -E 's/.*ae_linear=([^ ]*) ae_angular=([^ ]*).*/\1,\2/' | paste -sd,)
    echo "$g,$lines"
  done
  ;;
esac
