# How the lobby finds a server for one new match: create one of these per hosted match
# (`kubectl create -f`, or the allocator service's REST/gRPC API with the same fields), then
# POST /api/matches to status.address : status.ports[name=http].port (host-match.sh does this).
#
# Selectors are tried in order (Agones' "high density game servers" pattern):
#   1. an Allocated server of the fleet that still takes matches (label set by the server
#      through the SDK: agones.dev/sdk-kappa-open = "true"), so matches pack onto few servers;
#   2. else a Ready server from the autoscaler's buffer (it becomes Allocated).
apiVersion: allocation.agones.dev/v1
kind: GameServerAllocation
metadata:
  generateName: kappa-match-
spec:
  scheduling: Packed
  selectors:
    - gameServerState: Allocated
      matchLabels:
        agones.dev/fleet: kappa
        agones.dev/sdk-kappa-open: "true"
    - gameServerState: Ready
      matchLabels:
        agones.dev/fleet: kappa
