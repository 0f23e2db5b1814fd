#!/usr/bin/env bash
# Builds both WebAssembly variants of the planner into web/generated/:
#   poise-mt  threads: nightly, std rebuilt with atomics, shared memory, rayon via wasm-bindgen-rayon
#   poise-st  single-threaded: stable, for pages that are not cross-origin isolated
# The app picks one at load time. Each variant has its own target dir so neither invalidates the other.
set -euo pipefail
cd "$(dirname "$0")/.."
BINDGEN="$PWD/.tools/bin/wasm-bindgen"
OUT="$PWD/web/generated"
PROFILE_DIR=release
say() { printf '\033[1m[wasm]\033[0m %s\n' "$*"; }

# `cargo rustc --crate-type cdylib` keeps LTO, which `cargo build` drops for a cdylib+rlib crate.
build() { # variant, toolchain, features, rustflags, extra cargo args...
  local variant=$1 tc=$2 features=$3 flags=$4; shift 4
  say "building $variant"
  RUSTFLAGS="$flags" cargo +"$tc" rustc -p poise-wasm --lib --release --target wasm32-unknown-unknown \
    --crate-type cdylib --target-dir "target/wasm-$variant" ${features:+--features $features} "$@" --quiet
  local wasm="target/wasm-$variant/wasm32-unknown-unknown/$PROFILE_DIR/poise_wasm.wasm"
  rm -rf "$OUT/poise-$variant"
  "$BINDGEN" --target web --out-dir "$OUT/poise-$variant" --out-name poise "$wasm"
  # The bare CLI writes no package.json; wasm-bindgen-rayon's worker helper imports the package folder.
  cat > "$OUT/poise-$variant/package.json" <<JSON
{ "name": "poise-$variant", "type": "module", "main": "poise.js", "module": "poise.js", "types": "poise.d.ts", "sideEffects": ["./snippets/*"] }
JSON
}

MT_FLAGS="-C target-feature=+atomics,+bulk-memory,+mutable-globals,+simd128"
for a in --shared-memory --max-memory=1073741824 --import-memory --export=__heap_base \
         --export=__wasm_init_tls --export=__tls_size --export=__tls_align --export=__tls_base; do
  MT_FLAGS="$MT_FLAGS -C link-arg=$a"
done

variants=${1:-"mt st"}
for v in $variants; do
  case $v in
    mt) build mt nightly threads "$MT_FLAGS" -Z build-std=panic_abort,std ;;
    st) build st stable "" "-C target-feature=+simd128" ;;
    *) echo "unknown variant $v (mt or st)"; exit 2 ;;
  esac
done
node scripts/check-wasm.mjs $variants
