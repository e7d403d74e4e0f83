#!/usr/bin/env bash
# Install everything needed to build and test frictopt (native + wasm32 + browser).
#
#   bash scripts/setup.sh          (also: npm run setup)
#
# Idempotent: every step checks first and does nothing when its piece is present.
# Steps:
#   1. base tools: cargo/rustup, node, npm, a C compiler
#   2. a Rust toolchain that can build wasm32-unknown-unknown, in this order:
#        a. $FRICTOPT_WASM_TOOLCHAIN if set (a rustup toolchain name, used as is)
#        b. rustup's default toolchain if it already has the wasm32 target
#        c. the `debian-web` toolchain if an earlier run set it up
#        d. `timeout 20 rustup target add wasm32-unknown-unknown`
#        e. Debian's rustc-web + rust-web-src + lld-22, with the wasm32 std built once
#           from source (-Zbuild-std) into its sysroot, linked as rustup toolchain `debian-web`
#      FRICTOPT_WASM_ROUTE=debian forces (e), =rustup forbids it.
#      The choice is written to target/toolchain.env, read by scripts/wasm-env.sh.
#   3. wasm-bindgen-cli at exactly the wasm-bindgen version of Cargo.lock, and wasm-pack
#   4. chromium + chromedriver (apt) for headless browser tests
#   5. npm dev dependencies (playwright-core, binaryen's wasm-opt)
#   6. cargo fetch, so the native and wasm builds have their crates
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

WASM_TARGET=wasm32-unknown-unknown
DEBIAN_TOOLCHAIN=debian-web
WASM_PACK_VERSION=0.15.1   # installed when no wasm-pack is on PATH (any present one is used)
ENV_FILE="$ROOT/target/toolchain.env"
START=$SECONDS

say()  { printf '[setup] %s\n' "$*"; }
die()  { printf '[setup] ERROR: %s\n' "$*" >&2; exit 1; }
have() { command -v "$1" >/dev/null 2>&1; }

case ":$PATH:" in *":$HOME/.cargo/bin:"*) ;; *) export PATH="$HOME/.cargo/bin:$PATH" ;; esac
export DEBIAN_FRONTEND=noninteractive

# ---------------------------------------------------------------- apt helpers
APT_UPDATED=0
SUDO=""
if [ "$(id -u)" -ne 0 ] && have sudo; then SUDO="sudo"; fi

apt_install() {
  # apt_install PKG... : install the Debian packages that are not installed yet.
  local missing=() p
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  have apt-get || die "need Debian packages (${missing[*]}) but apt-get is not available; install them by hand"
  if [ "$(id -u)" -ne 0 ] && [ -z "$SUDO" ]; then
    die "need Debian packages (${missing[*]}); run as root or install them: apt-get install ${missing[*]}"
  fi
  if [ "$APT_UPDATED" -eq 0 ]; then
    say "apt-get update"
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -q >/dev/null \
      || die "apt-get update failed"
    APT_UPDATED=1
  fi
  say "apt-get install ${missing[*]}"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get -y -q install "${missing[@]}" \
    || die "apt-get install ${missing[*]} failed"
}

# ---------------------------------------------------------------- 1. base tools
have cargo  || die "cargo not found: install Rust (rustup) first"
have rustc  || die "rustc not found: install Rust (rustup) first"
have node   || die "node not found: install Node.js >= 18"
have npm    || die "npm not found: install npm"
have cc || have gcc || apt_install gcc libc6-dev
have cc || have gcc || die "no C compiler (cc/gcc) found; native builds need one"
NODE_MAJOR="$(node -p 'process.versions.node.split(".")[0]')"
[ "$NODE_MAJOR" -ge 18 ] || die "node $(node --version) is too old: need >= 18"
say "base: $(rustc --version), node $(node --version), npm $(npm --version)"

# ---------------------------------------------------------------- 2. wasm32 toolchain
# has_wasm_std [TOOLCHAIN]: does this toolchain's sysroot have the wasm32 std?
has_wasm_std() {
  local libdir
  if [ -n "${1:-}" ]; then
    libdir="$(RUSTUP_TOOLCHAIN="$1" rustc --print target-libdir --target "$WASM_TARGET" 2>/dev/null)" || return 1
  else
    libdir="$(rustc --print target-libdir --target "$WASM_TARGET" 2>/dev/null)" || return 1
  fi
  compgen -G "$libdir/libstd-*.rlib" >/dev/null && compgen -G "$libdir/libtest-*.rlib" >/dev/null
}

debian_toolchain_linked() {
  have rustup && rustup toolchain list 2>/dev/null | grep -q "^$DEBIAN_TOOLCHAIN"
}

setup_debian_toolchain() {
  say "falling back to Debian's rustc-web toolchain (rustc-web, cargo-web, rust-web-src, lld-22)"
  apt_install rustc-web cargo-web rust-web-src lld-22
  [ -x /usr/bin/rustc ] && [ -x /usr/bin/cargo ] || die "Debian rustc-web did not provide /usr/bin/rustc and /usr/bin/cargo"
  have rust-lld || [ -x /usr/bin/rust-lld ] || die "rust-lld (from lld-22) not found; wasm32 linking needs it"
  local sysroot libdir
  sysroot="$(/usr/bin/rustc --print sysroot)"
  libdir="$sysroot/lib/rustlib/$WASM_TARGET/lib"
  local stamp="$libdir/.frictopt-std-stamp"
  local want; want="$(/usr/bin/rustc -vV | tr '\n' ' ')"
  if compgen -G "$libdir/libstd-*.rlib" >/dev/null && compgen -G "$libdir/libtest-*.rlib" >/dev/null \
     && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    say "wasm32 std already built in $libdir"
  else
    [ -f "$sysroot/lib/rustlib/src/rust/library/Cargo.lock" ] \
      || die "std sources not found at $sysroot/lib/rustlib/src/rust/library (package rust-web-src)"
    say "building the wasm32 std from source with -Zbuild-std (one time, about a minute)"
    local tmp; tmp="$(mktemp -d /tmp/frictopt-wasm-std.XXXXXX)"
    mkdir -p "$tmp/src"
    cat >"$tmp/Cargo.toml" <<'EOF'
[package]
name = "frictopt_wasm_std_probe"
version = "0.0.0"
edition = "2021"

[lib]
path = "src/lib.rs"

[workspace]
EOF
    echo 'pub fn probe() -> usize { std::vec![1usize, 2, 3].len() }' >"$tmp/src/lib.rs"
    local t0=$SECONDS
    ( cd "$tmp" && env -u RUSTUP_TOOLCHAIN -u CARGO_TARGET_DIR -u RUSTFLAGS \
        RUSTC_BOOTSTRAP=1 RUSTC=/usr/bin/rustc \
        /usr/bin/cargo build --release --target "$WASM_TARGET" -Zbuild-std=std,panic_abort,test ) \
      || die "building the wasm32 std with Debian's rustc failed (see output above)"
    $SUDO mkdir -p "$libdir"
    # Remove an older copy first, so two std versions never sit side by side.
    $SUDO find "$libdir" -maxdepth 1 -name '*.rlib' -delete
    local n=0 f
    for f in "$tmp/target/$WASM_TARGET/release/deps/"*.rlib; do
      case "$(basename "$f")" in libfrictopt_wasm_std_probe-*) continue ;; esac
      $SUDO cp "$f" "$libdir/"
      n=$((n + 1))
    done
    echo "$want" | $SUDO tee "$stamp" >/dev/null
    rm -rf "$tmp"
    say "installed $n wasm32 std rlibs into $libdir ($((SECONDS - t0)) s)"
  fi
  if ! debian_toolchain_linked; then
    say "rustup toolchain link $DEBIAN_TOOLCHAIN /usr"
    rustup toolchain link "$DEBIAN_TOOLCHAIN" /usr || die "rustup toolchain link $DEBIAN_TOOLCHAIN /usr failed"
  fi
  has_wasm_std "$DEBIAN_TOOLCHAIN" || die "toolchain $DEBIAN_TOOLCHAIN still has no wasm32 std"
}

try_rustup_target() {
  have rustup || return 1
  say "trying: timeout 20 rustup target add $WASM_TARGET"
  if timeout 20 rustup target add "$WASM_TARGET" </dev/null; then
    has_wasm_std && return 0
  fi
  say "rustup target add failed or timed out"
  return 1
}

# FRICTOPT_WASM_ROUTE: auto (default) | rustup (never the Debian fallback) | debian (force it)
ROUTE="${FRICTOPT_WASM_ROUTE:-auto}"
case "$ROUTE" in auto|rustup|debian) ;; *) die "FRICTOPT_WASM_ROUTE must be auto, rustup or debian (got '$ROUTE')" ;; esac
WASM_TOOLCHAIN=""
if [ -n "${FRICTOPT_WASM_TOOLCHAIN:-}" ]; then
  WASM_TOOLCHAIN="$FRICTOPT_WASM_TOOLCHAIN"
  has_wasm_std "$WASM_TOOLCHAIN" || die "FRICTOPT_WASM_TOOLCHAIN=$WASM_TOOLCHAIN has no $WASM_TARGET std"
  say "wasm32 toolchain: $WASM_TOOLCHAIN (from FRICTOPT_WASM_TOOLCHAIN)"
elif [ "$ROUTE" = debian ]; then
  setup_debian_toolchain
  WASM_TOOLCHAIN="$DEBIAN_TOOLCHAIN"
  say "wasm32 toolchain: $DEBIAN_TOOLCHAIN ($(RUSTUP_TOOLCHAIN=$DEBIAN_TOOLCHAIN rustc --version)), forced by FRICTOPT_WASM_ROUTE=debian"
elif has_wasm_std; then
  say "wasm32 toolchain: default ($(rustc --version)) already has $WASM_TARGET"
elif [ "$ROUTE" = auto ] && debian_toolchain_linked && has_wasm_std "$DEBIAN_TOOLCHAIN"; then
  WASM_TOOLCHAIN="$DEBIAN_TOOLCHAIN"
  say "wasm32 toolchain: $DEBIAN_TOOLCHAIN ($(RUSTUP_TOOLCHAIN=$DEBIAN_TOOLCHAIN rustc --version)), set up earlier"
elif try_rustup_target; then
  say "wasm32 toolchain: default ($(rustc --version)) with $WASM_TARGET from rustup"
elif [ "$ROUTE" = rustup ]; then
  die "rustup could not add $WASM_TARGET and FRICTOPT_WASM_ROUTE=rustup forbids the Debian fallback"
else
  setup_debian_toolchain
  WASM_TOOLCHAIN="$DEBIAN_TOOLCHAIN"
  say "wasm32 toolchain: $DEBIAN_TOOLCHAIN ($(RUSTUP_TOOLCHAIN=$DEBIAN_TOOLCHAIN rustc --version))"
fi

mkdir -p "$ROOT/target"
{
  echo "# Written by scripts/setup.sh; read by scripts/wasm-env.sh. Empty = rustup's default."
  echo "FRICTOPT_WASM_TOOLCHAIN=\"$WASM_TOOLCHAIN\""
} >"$ENV_FILE"

# ---------------------------------------------------------------- 3. wasm-bindgen-cli + wasm-pack
# The CLI must be exactly the wasm-bindgen crate version in Cargo.lock.
if [ ! -f Cargo.lock ]; then
  say "no Cargo.lock yet: cargo generate-lockfile"
  cargo generate-lockfile
fi
WBG_VERSION="$(awk '/^\[\[package\]\]/{n=""} /^name = "wasm-bindgen"$/{n=1; next} n && /^version = /{gsub(/"/,"",$3); print $3; exit}' Cargo.lock)"
if [ -z "$WBG_VERSION" ]; then
  # Not in the lock (e.g. no wasm deps resolved yet): use the `=X` pin of Cargo.toml.
  WBG_VERSION="$(sed -n 's/^wasm-bindgen *= *"=\([0-9.]*\)".*/\1/p' Cargo.toml | head -n1)"
fi
[ -n "$WBG_VERSION" ] || die "cannot find the wasm-bindgen version in Cargo.lock or Cargo.toml"

installed_wbg() { wasm-bindgen --version 2>/dev/null | awk '{print $2}'; }
installed_runner() { wasm-bindgen-test-runner --version 2>/dev/null | awk '{print $2}'; }
if [ "$(installed_wbg)" = "$WBG_VERSION" ] && [ "$(installed_runner)" = "$WBG_VERSION" ]; then
  say "wasm-bindgen-cli $WBG_VERSION present"
else
  say "cargo install wasm-bindgen-cli --version $WBG_VERSION (found: '$(installed_wbg)'; takes a few minutes)"
  env -u RUSTUP_TOOLCHAIN cargo install wasm-bindgen-cli --version "$WBG_VERSION" --force \
    || die "cargo install wasm-bindgen-cli --version $WBG_VERSION failed"
  [ "$(installed_wbg)" = "$WBG_VERSION" ] \
    || die "wasm-bindgen on PATH is '$(installed_wbg)' ($(command -v wasm-bindgen)), need $WBG_VERSION"
fi

if have wasm-pack; then
  say "$(wasm-pack --version) present"
else
  say "cargo install wasm-pack --version $WASM_PACK_VERSION (takes a few minutes)"
  env -u RUSTUP_TOOLCHAIN cargo install wasm-pack --version "$WASM_PACK_VERSION" \
    || die "cargo install wasm-pack --version $WASM_PACK_VERSION failed"
  have wasm-pack || die "wasm-pack not on PATH after install (is ~/.cargo/bin on PATH?)"
fi

# ---------------------------------------------------------------- 4. browser
if have chromedriver && { have chromium || have chromium-browser || have google-chrome; }; then
  say "browser: $(chromedriver --version 2>/dev/null | head -n1)"
else
  apt_install chromium chromium-driver
  have chromedriver || die "chromedriver not found after installing chromium-driver"
  have chromium || die "chromium not found after installing chromium"
  say "browser: $(chromedriver --version 2>/dev/null | head -n1)"
fi

# ---------------------------------------------------------------- 5. npm dev dependencies
npm_stamp="node_modules/.package-lock.json"
if [ -f package-lock.json ]; then
  if [ -f "$npm_stamp" ] && [ "$npm_stamp" -nt package-lock.json ] && [ "$npm_stamp" -nt package.json ]; then
    say "node_modules up to date"
  else
    say "npm ci"
    npm ci --no-audit --no-fund || die "npm ci failed"
  fi
else
  say "npm install (no package-lock.json yet)"
  npm install --no-audit --no-fund || die "npm install failed"
fi
[ -x node_modules/.bin/wasm-opt ] || die "node_modules/.bin/wasm-opt missing (npm package binaryen)"
node_modules/.bin/wasm-opt --version >/dev/null 2>&1 || die "node_modules/.bin/wasm-opt does not run"
say "wasm-opt: $(node_modules/.bin/wasm-opt --version)"
[ -d node_modules/playwright-core ] || die "node_modules/playwright-core missing"

# ---------------------------------------------------------------- 6. crates
say "cargo fetch"
cargo fetch -q || die "cargo fetch failed"

say "done in $((SECONDS - START)) s (wasm32 toolchain: ${WASM_TOOLCHAIN:-default})"
