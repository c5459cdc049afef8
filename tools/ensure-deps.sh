#!/usr/bin/env bash
# Install what `make test` needs and this machine lacks (the one home of that list: `make test`,
# `make` targets that need node modules, `.ci/run` and the offline validators all call it).
# Idempotent: when everything is present it only looks (no apt-get update, no network).
#
#   tools/ensure-deps.sh                # every group (make deps, the first step of make test)
#   tools/ensure-deps.sh node compose   # only these groups
#
# Groups (README.md "Prerequisites" says the same):
#   base     make (Debian)
#   rust     rustup components rustfmt and clippy, the wasm32-unknown-unknown target, protoc
#            (Debian protobuf-compiler: the `agones` feature of kappa-server compiles the SDK protos)
#   node     node_modules from package-lock.json (`npm ci`, when missing or older than the lock)
#   e2e      Debian's chromium (headless, for the browser tests; $CHROMIUM overrides its path)
#   fuzz     the nightly toolchain (minimal profile) and cargo-fuzz (crates.io)
#   compose  Debian's docker-compose 1.29 (the compose file's offline validator)
#   agones   Debian's jq and shellcheck, kubernetes-validate (PyPI), protoc
# Rust (rustup) and Node.js 20 with npm themselves are prerequisites, not installed here.
set -euo pipefail
cd "$(dirname "$0")/.."

KUBERNETES_VALIDATE_VERSION=1.37.0
ALL_GROUPS=(base rust node e2e fuzz compose agones)

groups=("$@")
[ ${#groups[@]} -gt 0 ] || groups=("${ALL_GROUPS[@]}")
for g in "${groups[@]}"; do
  [[ " ${ALL_GROUPS[*]} " == *" $g "* ]] || { echo "ensure-deps: unknown group '$g' (one of: ${ALL_GROUPS[*]})" >&2; exit 2; }
done
want() { [[ " ${groups[*]} " == *" $1 "* ]]; }
has() { command -v "$1" >/dev/null 2>&1; }
need_tool() { # command, what to install: a prerequisite this script does not install
  has "$1" || { echo "ensure-deps: '$1' is missing: install $2 (README.md, Prerequisites)" >&2; exit 1; }
}

# As root, or through sudo when there is one.
as_root=()
if [ "$(id -u)" -ne 0 ]; then
  if has sudo; then as_root=(sudo); fi
fi
run_root() { "${as_root[@]}" "$@"; }

# 1. Debian packages, gathered so that apt-get update runs at most once.
apt=()
add_apt() { [[ " ${apt[*]} " == *" $1 "* ]] || apt+=("$1"); }
if want base; then has make || add_apt make; fi
if want rust || want agones; then has protoc || add_apt protobuf-compiler; fi
if want e2e; then [ -x "${CHROMIUM:-/usr/bin/chromium}" ] || add_apt chromium; fi
if want compose; then has docker-compose || add_apt docker-compose; fi
if want agones; then
  has jq || add_apt jq
  has shellcheck || add_apt shellcheck
fi
if [ ${#apt[@]} -gt 0 ]; then
  has apt-get || { echo "ensure-deps: missing ${apt[*]} and no apt-get to install them" >&2; exit 1; }
  echo "ensure-deps: installing ${apt[*]} (Debian)"
  run_root apt-get update -qq
  run_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${apt[@]}" >/dev/null
fi

# 2. Rust: components and the wasm target of the toolchain this directory uses.
if want rust || want fuzz; then
  need_tool rustup "Rust through rustup"
fi
if want rust; then
  installed=$(rustup component list --installed)
  for c in rustfmt clippy; do
    grep -q "^$c" <<<"$installed" || { echo "ensure-deps: rustup component add $c"; rustup component add "$c"; }
  done
  rustup target list --installed | grep -qx wasm32-unknown-unknown \
    || { echo "ensure-deps: rustup target add wasm32-unknown-unknown"; rustup target add wasm32-unknown-unknown; }
fi
if want fuzz; then
  rustup toolchain list | grep -q '^nightly' \
    || { echo "ensure-deps: installing the nightly toolchain"; rustup toolchain install nightly --profile minimal; }
  has cargo-fuzz || { echo "ensure-deps: cargo install cargo-fuzz"; cargo install cargo-fuzz --locked; }
fi

# 3. Node modules: npm ci when node_modules is missing or older than the lock file (npm writes
#    node_modules/.package-lock.json on every install).
if want node; then
  need_tool npm "Node.js 20 with npm"
  stamp=node_modules/.package-lock.json
  if [ ! -f "$stamp" ] || [ package-lock.json -nt "$stamp" ]; then
    echo "ensure-deps: npm ci"
    npm ci --no-audit --no-fund
  fi
fi

# 4. Python: the Kubernetes schema validator of tests/agones/validate.sh.
if want agones; then
  need_tool python3 "Python 3 with pip"
  # find_spec looks for the modules without importing them (an import costs half a second).
  if ! python3 -c 'import importlib.util as u, sys
sys.exit(not all(u.find_spec(m) for m in ("kubernetes_validate", "jsonschema", "yaml")))' 2>/dev/null; then
    echo "ensure-deps: installing kubernetes-validate $KUBERNETES_VALIDATE_VERSION (PyPI)"
    python3 -m pip install -q --disable-pip-version-check "kubernetes-validate==$KUBERNETES_VALIDATE_VERSION"
  fi
fi
