#!/usr/bin/env bash
# Validate docker-compose.yml and the Dockerfile without a Docker engine (CI has none):
#   bash tests/compose/validate.sh
# Installs Debian's docker-compose (1.29) when it is missing (tools/ensure-deps.sh compose), then
# checks that the file parses with and without the `bots` profile, and that the Dockerfile keeps
# the promised shape.
set -euo pipefail
cd "$(dirname "$0")/../.."

tools/ensure-deps.sh compose

docker-compose -f docker-compose.yml config -q
docker-compose -f docker-compose.yml --profile bots config -q

services=$(docker-compose -f docker-compose.yml --profile bots config --services | sort | tr '\n' ' ')
[ "$services" = "bots server " ] || { echo "compose: services are '$services', want 'bots server'"; exit 1; }
if grep -qE '^name:' docker-compose.yml; then
  echo "compose: no top-level name: (docker-compose 1.29 rejects it)"; exit 1
fi

# The Dockerfile: multi-stage, the README's build commands, a small non-root runtime with a
# healthcheck on /healthz and a replay volume, listening on every interface inside.
need() {
  grep -qE -- "$1" Dockerfile || { echo "compose: Dockerfile lacks: $1"; exit 1; }
}
need '^FROM node:20[^ ]* AS client'
need 'npm ci'
need 'npm run build -w client'
need '^FROM rust:[^ ]+ AS server'
need 'cargo build --release --locked -p kappa-server'
# The Agones image: `--build-arg FEATURES=agones` (deploy/agones/README.md).
need '^ARG FEATURES='
need '\$\{FEATURES:\+--features "\$FEATURES"\}'
need 'protobuf-compiler'
need '^FROM debian:bookworm-slim'
need '^USER kappa'
need '^HEALTHCHECK .*'
need '/healthz'
need '^VOLUME \["/data/replays"\]'
need '0\.0\.0\.0:8080'
[ -f .dockerignore ] && grep -qx 'target' .dockerignore || { echo "compose: .dockerignore must exclude target"; exit 1; }

echo "compose: docker-compose.yml and Dockerfile are valid"
