#!/usr/bin/env bash
# Run wasm commands with the toolchain chosen by scripts/setup.sh (target/toolchain.env).
#
#   bash scripts/wasm-env.sh build          release build of the page package into www/pkg,
#                                           then binaryen's wasm-opt, prints the .wasm size,
#                                           then writes the publishable page into dist/
#   bash scripts/wasm-env.sh test-browser   wasm-bindgen-test suite tests/web.rs in headless Chromium
#                                           (via `wasm-pack test --headless --chrome`; FRICTOPT_WASM_TEST_VIA=cargo: the runner directly)
#   bash scripts/wasm-env.sh e2e            node tests/e2e/run.mjs (skipped if it does not exist)
#   bash scripts/wasm-env.sh exec CMD...    any command, e.g. `exec cargo build --target wasm32-unknown-unknown`
#
# Environment: WASM_RUST_OPT_LEVEL (rustc opt-level of the page build, default s),
# WASM_OPT_LEVEL (wasm-opt level, default -Os), WASM_SIZE_LIMIT_KB (default 823; over it only
# warns unless WASM_SIZE_STRICT=1).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
ENV_FILE="$ROOT/target/toolchain.env"

say() { printf '[wasm] %s\n' "$*"; }
die() { printf '[wasm] ERROR: %s\n' "$*" >&2; exit 1; }

[ -f "$ENV_FILE" ] || die "$ENV_FILE missing: run \`npm run setup\` (bash scripts/setup.sh) first"
# shellcheck disable=SC1090
. "$ENV_FILE"
export PATH="$HOME/.cargo/bin:$ROOT/node_modules/.bin:$PATH"
if [ -n "${FRICTOPT_WASM_TOOLCHAIN:-}" ]; then
  export RUSTUP_TOOLCHAIN="$FRICTOPT_WASM_TOOLCHAIN"
fi

# wasm features current rustc emits for wasm32-unknown-unknown; wasm-opt must accept them.
WASM_OPT_FEATURES=(--enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext
  --enable-mutable-globals --enable-reference-types --enable-multivalue)

kb() { awk -v b="$1" 'BEGIN { printf "%.1f", b / 1024 }'; }

cmd="${1:-}"
[ $# -gt 0 ] && shift
case "$cmd" in
  build)
    say "toolchain: ${RUSTUP_TOOLCHAIN:-default} ($(rustc --version))"
    # The page build uses opt-level "s", as the native release profile: measured with both
    # builds loaded in one page and run in turn (a drag's warm solves, least of 9 runs), "s"
    # solves 25-33% faster than "z" for 97 KB more (641 KB, 266 KB gzipped, against 544 KB,
    # 235 KB); "3" with wasm-opt -O3 is no faster than "s" and 770 KB. Under LTO the crate's
    # own level decides: "s" for frictopt and nalgebra alone, "z" elsewhere, gives the same.
    rust_level="${WASM_RUST_OPT_LEVEL:-s}"
    # cargo takes the letters as strings and the numbers as integers
    case "$rust_level" in [0-3]) level_toml="$rust_level" ;; *) level_toml="\"$rust_level\"" ;; esac
    wasm-pack build --release --target web --out-dir www/pkg --no-typescript "$@" \
      -- --config "profile.release.opt-level=$level_toml"
    wasm="www/pkg/frictopt_bg.wasm"
    [ -f "$wasm" ] || die "$wasm not produced"
    before=$(stat -c %s "$wasm")
    level="${WASM_OPT_LEVEL:--Os}"
    wasm-opt "$level" "${WASM_OPT_FEATURES[@]}" "$wasm" -o "$wasm.opt"
    mv "$wasm.opt" "$wasm"
    after=$(stat -c %s "$wasm")
    say "wasm-opt $level: $wasm $(kb "$before") KB -> $(kb "$after") KB"
    limit="${WASM_SIZE_LIMIT_KB:-823}"
    if [ "$after" -gt $((limit * 1024)) ]; then
      msg="$wasm is $(kb "$after") KB, over the ${limit} KB budget"
      if [ "${WASM_SIZE_STRICT:-0}" = 1 ]; then die "$msg"; else say "WARNING: $msg"; fi
    fi
    echo "wasm size: $(kb "$after") KB ($wasm)"
    # The publishable page: index.html and everything it loads, into dist/ (scripts/dist.mjs).
    node scripts/dist.mjs
    ;;
  test-browser)
    say "toolchain: ${RUSTUP_TOOLCHAIN:-default} ($(rustc --version))"
    command -v chromedriver >/dev/null 2>&1 || die "chromedriver not on PATH: run npm run setup"
    # webdriver.json (crate root) adds Chromium flags for root / a closed network; the runner
    # itself adds headless, no-sandbox and disable-dev-shm-usage.
    if [ "${FRICTOPT_WASM_TEST_VIA:-wasm-pack}" = wasm-pack ]; then
      # wasm-pack builds *every* test target (`cargo build --tests`) for wasm32 first.
      wasm-pack test --headless --chrome --chromedriver "$(command -v chromedriver)" "$@" -- --test web
    else
      # What `wasm-pack test --headless --chrome` runs in the end, limited to tests/web.rs, so
      # native-only test files need not compile for wasm32.
      CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER="$(command -v wasm-bindgen-test-runner)" \
      CHROMEDRIVER="$(command -v chromedriver)" WASM_BINDGEN_TEST_ONLY_WEB=1 \
        cargo test --target wasm32-unknown-unknown --test web "$@"
    fi
    ;;
  e2e)
    if [ -f tests/e2e/run.mjs ]; then
      node tests/e2e/run.mjs "$@"
    else
      say "tests/e2e/run.mjs not found: e2e tests skipped"
    fi
    ;;
  exec)
    [ $# -gt 0 ] || die "usage: wasm-env.sh exec CMD..."
    exec "$@"
    ;;
  *)
    die "usage: wasm-env.sh build|test-browser|e2e|exec CMD..."
    ;;
esac
