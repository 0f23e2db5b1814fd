#!/usr/bin/env bash
# Idempotent set-up of everything Poise needs on a fresh machine. Quick when all is there.
#   scripts/setup.sh            toolchains, wasm-bindgen CLI, npm packages
#   scripts/setup.sh --browser  the same plus Debian's Chromium for the Playwright tests
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_BINDGEN_VERSION=0.2.130   # must equal the wasm-bindgen crate pinned in planner-wasm/wasm/Cargo.toml
TOOLS="$PWD/.tools"
say() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }

# Rust: stable for native code and the single-threaded wasm, nightly with rust-src for the threaded one.
command -v rustup >/dev/null || { echo "rustup is required (https://rustup.rs)"; exit 1; }
rustup toolchain list | grep -q '^nightly' || { say "installing the nightly toolchain"; rustup toolchain install nightly --profile minimal; }
for tc in stable nightly; do
  rustup +$tc target list --installed | grep -q wasm32-unknown-unknown \
    || { say "adding wasm32-unknown-unknown to $tc"; rustup +$tc target add wasm32-unknown-unknown; }
done
rustup +nightly component list --installed | grep -q '^rust-src' \
  || { say "adding rust-src to nightly"; rustup component add rust-src --toolchain nightly; }
rustup component list --installed | grep -q '^clippy' || rustup component add clippy
rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt

# wasm-bindgen CLI, exactly the crate's version, in a project-local folder (reuse one on PATH if it matches).
have_bindgen() { [ -x "$1" ] && "$1" --version 2>/dev/null | grep -q " $WASM_BINDGEN_VERSION\$"; }
if ! have_bindgen "$TOOLS/bin/wasm-bindgen"; then
  other=$(command -v wasm-bindgen || true)
  if [ -n "$other" ] && have_bindgen "$other"; then
    mkdir -p "$TOOLS/bin" && ln -sf "$other" "$TOOLS/bin/wasm-bindgen"
  else
    say "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION into .tools (about 3 minutes, once)"
    cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --root "$TOOLS"
  fi
fi

# npm packages.
if [ ! -d node_modules ] || [ package.json -nt node_modules/.package-lock.json ] \
   || { [ -f package-lock.json ] && [ package-lock.json -nt node_modules/.package-lock.json ]; }; then
  say "installing npm packages"
  if [ -f package-lock.json ]; then npm ci --no-audit --no-fund; else npm install --no-audit --no-fund; fi
fi

# Pinocchio (PyPI "pin", binary wheels, about 15 s) for the CLI's independent balance-residual check
# (scripts/check_residual_pinocchio.py, run by planner-wasm/cli/tests/plan.rs). Optional: without
# python3 the test says "skipped: pinocchio not installed".
PIN_VERSION=4.1.0
if command -v python3 >/dev/null && ! python3 -c "import pinocchio" 2>/dev/null; then
  say "installing Pinocchio $PIN_VERSION (pip install pin)"
  python3 -m pip install --quiet "pin==$PIN_VERSION" || say "could not install Pinocchio; its check will be skipped"
fi

if [ "${1:-}" = "--browser" ] && [ ! -x /usr/bin/chromium ]; then
  say "installing Debian's Chromium for the browser tests"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium
fi
say "ready"
