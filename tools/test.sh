#!/usr/bin/env bash
# Every check CI runs: system packages, formatting, lints, and the whole test suite on a real
# Vulkan device (lavapipe on machines without a GPU) with validation + synchronization
# validation on. Starts Xvfb for the viewer test when no display is set.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup.sh

export NALU_VALIDATION=1
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/nalu-xdg.XXXXXX)}"
chmod 700 "$XDG_RUNTIME_DIR"
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"

XVFB_PID=""
cleanup() { [ -n "$XVFB_PID" ] && kill "$XVFB_PID" 2>/dev/null || true; }
trap cleanup EXIT
if [ -z "${DISPLAY:-}" ] && command -v Xvfb >/dev/null 2>&1; then
  for n in 99 98 97 96; do
    if [ ! -e "/tmp/.X11-unix/X$n" ]; then
      Xvfb ":$n" -screen 0 1280x800x24 -nolisten tcp >/tmp/nalu-xvfb.log 2>&1 &
      XVFB_PID=$!
      export DISPLAY=":$n"
      sleep 1
      break
    fi
  done
fi

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
echo "== cargo test (NALU_VALIDATION=1, DISPLAY=${DISPLAY:-none})"
cargo test --workspace
