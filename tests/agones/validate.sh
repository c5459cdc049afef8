#!/usr/bin/env bash
# Validate the Agones deployment offline (CI has no cluster):   bash tests/agones/validate.sh
#  1. deploy/agones/*.yaml against Kubernetes' schemas (kubernetes-validate, PyPI) and the Agones
#     schemas kept in tests/agones/schemas/, plus Agones' admission rules and agreement with the
#     code (tests/agones/validate.py; it also proves each check can fail);
#  2. the SDK protos vendored for the test sidecar are still the `agones` crate's;
#  3. deploy/agones/host-match.sh (the lobby's allocate-then-create flow) passes shellcheck and
#     does the right thing against a stand-in kubectl and curl.
# Installs what it lacks (tools/ensure-deps.sh agones: kubernetes-validate from PyPI, Debian's jq
# and shellcheck). Exits non-zero on any problem.
set -euo pipefail
cd "$(dirname "$0")/../.."

tools/ensure-deps.sh agones

# 1. The manifests.
python3 tests/agones/validate.py

# 2. The vendored protos are the ones the `agones` crate in Cargo.lock compiles.
manifest=$(cargo metadata --format-version 1 --locked --all-features --filter-platform "$(rustc -vV | sed -n "s/^host: //p")" --manifest-path server/kappa-server/Cargo.toml \
  | jq -r '.packages[] | select(.name == "agones") | .manifest_path')
[ -n "$manifest" ] || { echo "agones: the agones crate is not in Cargo.lock"; exit 1; }
crate_protos=$(dirname "$manifest")/proto
vendored=server/kappa-server/tests/agones/proto
for pair in \
  "sdk/sdk.proto sdk.proto" \
  "googleapis/google/api/annotations.proto google/api/annotations.proto" \
  "googleapis/google/api/http.proto google/api/http.proto" \
  "grpc-gateway/protoc-gen-openapiv2/options/annotations.proto protoc-gen-openapiv2/options/annotations.proto" \
  "grpc-gateway/protoc-gen-openapiv2/options/openapiv2.proto protoc-gen-openapiv2/options/openapiv2.proto"; do
  read -r from to <<<"$pair"
  cmp -s "$crate_protos/$from" "$vendored/$to" \
    || { echo "agones: $vendored/$to differs from the agones crate's $from: copy it over"; exit 1; }
done
echo "agones: vendored SDK protos match $(basename "$(dirname "$manifest")")"

# 3. host-match.sh against a stand-in kubectl (first no server free, then one at 127.0.0.1) and
#    curl (the first server refuses: it started draining), so both retry paths run.
shellcheck deploy/agones/host-match.sh
fake=$(mktemp -d)
trap 'rm -rf "$fake"' EXIT
cat >"$fake/kubectl" <<'FAKE'
#!/usr/bin/env bash
n=$(( $(cat "$FAKE_DIR/kubectl.n" 2>/dev/null || echo 0) + 1 )); echo "$n" >"$FAKE_DIR/kubectl.n"
echo "$*" >>"$FAKE_DIR/kubectl.args"
if [ "$n" = 1 ]; then echo '{"status":{"state":"UnAllocated"}}'; exit 0; fi
printf '{"status":{"state":"Allocated","gameServerName":"kappa-%s","address":"127.0.0.1","ports":[{"name":"http","port":%s}]}}\n' "$n" "$((7000 + n))"
FAKE
cat >"$fake/curl" <<'FAKE'
#!/usr/bin/env bash
n=$(( $(cat "$FAKE_DIR/curl.n" 2>/dev/null || echo 0) + 1 )); echo "$n" >"$FAKE_DIR/curl.n"
echo "$*" >>"$FAKE_DIR/curl.args"
if [ "$n" = 1 ]; then echo "curl: (22) The requested URL returned error: 503" >&2; exit 22; fi
echo '{"id":"00aa11bb22cc33dd","code":"K4PPA0","join_url":"/?match=00aa11bb22cc33dd&role=player","spectate_url":"/?match=00aa11bb22cc33dd&role=spectator","ws_url":"/ws/00aa11bb22cc33dd"}'
FAKE
chmod +x "$fake/kubectl" "$fake/curl"
out=$(FAKE_DIR=$fake PATH="$fake:$PATH" KUBECTL="$fake/kubectl" NAMESPACE=games \
  bash deploy/agones/host-match.sh genus2 4 2>"$fake/stderr")
expect() {
  [ "$1" = "$2" ] || { echo "agones: host-match.sh: $3: got '$1', want '$2'"; cat "$fake/stderr"; exit 1; }
}
expect "$(jq -r .join <<<"$out")" "http://127.0.0.1:7003/?match=00aa11bb22cc33dd&role=player" "join URL"
expect "$(jq -r .game_server <<<"$out")" "kappa-3" "game server"
expect "$(cat "$fake/kubectl.n")" "3" "allocations (one UnAllocated, one refused, one used)"
expect "$(sed -n 1p "$fake/kubectl.args")" "create -n games -f $PWD/deploy/agones/gameserverallocation.yaml -o json" "kubectl call"
grep -q -- '-d {"surface":"genus2","max_players":4} http://127.0.0.1:7003/api/matches' "$fake/curl.args" \
  || { echo "agones: host-match.sh posted: $(cat "$fake/curl.args")"; exit 1; }
echo "agones: host-match.sh allocates, retries and creates the match"
echo "agones: deployment valid"
