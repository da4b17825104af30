#!/usr/bin/env bash
# The device check for a lent NVIDIA GPU (the `device` tool), in one run of under 8 minutes:
# build (release), `nalu info`, `nalu profile --json` (default scene, and head shaking on the
# forward, resolve, kbuffer, kbuffer + compute raster and its splitting -aa variant at 1280x720), `nalu bench main --quick`,
# `nalu bench sim --quick` (its layout table: one invocation per strand against vertex lanes); every output in one folder.
#   tools/gpu-check.sh [OUT_DIR]   (default: $OUT if set, else ./gpu-check)
# Each step has its own time limit, so a slow step leaves the others' results; the summary
# (summary.txt) says which finished. Validation stays off: this measures speed.
set -uo pipefail
cd "$(dirname "$0")/.."
out="${1:-${OUT:-gpu-check}}"
mkdir -p "$out"
log() { echo "[$(date +%H:%M:%S)] $*" | tee -a "$out/summary.txt"; }
step() { # step NAME SECONDS CMD...: runs CMD with a limit, its output into NAME.txt
  local name=$1 limit=$2; shift 2
  local t0=$SECONDS
  if timeout "$limit" "$@" >"$out/$name.txt" 2>&1; then
    log "$name: ok in $((SECONDS - t0)) s"
  else
    log "$name: FAILED or timed out (rc $?) after $((SECONDS - t0)) s; tail:"
    tail -5 "$out/$name.txt" | tee -a "$out/summary.txt"
  fi
}
log "gpu-check on $(hostname), $(nproc) cores"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv >"$out/nvidia-smi.txt" 2>&1
step build 300 cargo build --release -p nalu
nalu=target/release/nalu
[ -x "$nalu" ] || { log "no binary: stopping"; exit 1; }
step info 30 "$nalu" info
step profile-default 60 "$nalu" profile --json --frames 30 --width 1280 --height 720
for variant in forward resolve kbuffer kbuffer-compute kbuffer-compute-aa; do
  path=${variant%%-*}
  raster=hardware
  [ "$variant" = kbuffer-compute ] && raster=compute
  [ "$variant" = kbuffer-compute-aa ] && raster=compute-aa
  printf '[render]\npath = "%s"\nraster = "%s"\nresolve_k = 4\n[motion]\npreset = "shake"\n' "$path" "$raster" \
    >"$out/shake-$variant.toml"
  step "profile-shake-$variant" 60 "$nalu" profile --json --frames 30 --width 1280 --height 720 \
    --scene "$out/shake-$variant.toml"
done
step bench-main 120 "$nalu" bench main --quick --out "$out/bench"
step bench-sim 60 "$nalu" bench sim --quick --out "$out/bench-sim"
log "done: results in $out"
