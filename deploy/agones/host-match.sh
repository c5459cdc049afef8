#!/usr/bin/env bash
# Host one match on the Agones fleet, as a lobby backend would: allocate a game server
# (gameserverallocation.yaml: pack onto an open Allocated server, else take a Ready one), create
# the match on it, print where players and spectators go.
#
#   deploy/agones/host-match.sh [SURFACE] [MAX_PLAYERS]     # torus | elliptic | genus2; 1..16
#
# Needs kubectl (allowed to create gameserverallocations in $NAMESPACE), curl and jq. Retries on
# the answers that are part of normal operation: no server free yet (the autoscaler is adding
# some), or a server that started draining between allocation and the POST (HTTP 503).
set -euo pipefail
surface=${1:-torus}
max_players=${2:-8}
namespace=${NAMESPACE:-default}
attempts=${ATTEMPTS:-5}
kubectl=${KUBECTL:-kubectl}
here=$(cd "$(dirname "$0")" && pwd)

for ((i = 1; i <= attempts; i++)); do
  allocation=$("$kubectl" create -n "$namespace" -f "$here/gameserverallocation.yaml" -o json)
  state=$(jq -r '.status.state' <<<"$allocation")
  if [ "$state" != "Allocated" ]; then
    echo "host-match: allocation $i/$attempts: $state (no game server free); retrying" >&2
    sleep 2
    continue
  fi
  address=$(jq -r '.status.address' <<<"$allocation")
  port=$(jq -r '.status.ports[] | select(.name == "http") | .port' <<<"$allocation")
  gameserver=$(jq -r '.status.gameServerName' <<<"$allocation")
  base="http://$address:$port"
  body=$(jq -cn --arg s "$surface" --argjson m "$max_players" '{surface: $s, max_players: $m}')
  if created=$(curl -fsS -X POST -H 'content-type: application/json' -d "$body" "$base/api/matches"); then
    jq --arg base "$base" --arg gs "$gameserver" \
      '{game_server: $gs, server: $base, id, code,
        join: ($base + .join_url), spectate: ($base + .spectate_url), ws: ($base + .ws_url)}' \
      <<<"$created"
    exit 0
  fi
  echo "host-match: $gameserver ($base) refused the match (draining or full); retrying" >&2
done
echo "host-match: no game server took the match after $attempts attempts" >&2
exit 1
