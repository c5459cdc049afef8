# Keeps a buffer of Ready (unallocated) kappa-server game servers for new matches. Allocated
# servers are never scaled down; Agones removes them when they call Shutdown.
apiVersion: autoscaling.agones.dev/v1
kind: FleetAutoscaler
metadata:
  name: kappa-autoscaler
  labels:
    app.kubernetes.io/name: kappa-arcade
spec:
  fleetName: kappa
  policy:
    type: Buffer
    buffer:
      # Ready servers kept in reserve: what the lobby can allocate while new pods start
      # (image pull + Ready takes ~10–30 s). A server takes up to KAPPA_AGONES_MATCHES_PER_SERVER
      # matches, so 2 Ready servers absorb a burst of 32 new matches.
      bufferSize: 2
      minReplicas: 2
      maxReplicas: 50
