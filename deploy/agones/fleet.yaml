# Kappa Arcade on Agones: a Fleet of kappa-server game servers (the repo's Dockerfile, built with
# the `agones` cargo feature — see README.md beside this file). Validated offline by
# tests/agones/validate.sh; apply with `kubectl apply -f deploy/agones/`.
apiVersion: agones.dev/v1
kind: Fleet
metadata:
  name: kappa
  labels:
    app.kubernetes.io/name: kappa-arcade
    app.kubernetes.io/component: game-server
spec:
  # The FleetAutoscaler (fleetautoscaler.yaml) owns this number once it runs.
  replicas: 2
  # Fill nodes before opening new ones (Agones' default; lets the cluster autoscaler remove
  # empty nodes). Allocation packs the same way (gameserverallocation.yaml).
  scheduling: Packed
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 25%
      maxUnavailable: 25%
  template:
    metadata:
      labels:
        app.kubernetes.io/name: kappa-arcade
    spec:
      container: kappa-server
      ports:
        # HTTP API + WebSocket on one TCP port. Agones picks a free host port on the node
        # (Dynamic) and reports it as status.ports[name=http].port.
        - name: http
          containerPort: 8080
          protocol: TCP
          portPolicy: Dynamic
      # Agones' health model, matched by the server's SDK timer (src/agones.rs: a ping every
      # 2 s while GET /healthz answers): a period of 5 s, Unhealthy after 3 missed periods.
      health:
        disabled: false
        initialDelaySeconds: 5
        periodSeconds: 5
        failureThreshold: 3
      sdkServer:
        logLevel: Info
      template:
        metadata:
          labels:
            app.kubernetes.io/name: kappa-arcade
        spec:
          # SIGTERM drains: kicks every client, ends every match, writes every replay (the match
          # tasks finish their tick at once; sessions get at most 8 s), then Shutdown.
          terminationGracePeriodSeconds: 30
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            runAsGroup: 10001
            fsGroup: 10001
          containers:
            - name: kappa-server
              # Replace with your registry's copy of the image (README.md: "Build the image").
              image: registry.example.com/kappa-arcade:agones
              imagePullPolicy: IfNotPresent
              args:
                - --bind
                - 0.0.0.0:8080
                - --static
                - /app/client
                - --data-dir
                - /data/replays
              env:
                - name: RUST_LOG
                  value: info
                # On Agones the sidecar injects AGONES_SDK_GRPC_PORT; `on` makes a missing
                # sidecar an error instead of a silent non-Agones run.
                - name: KAPPA_AGONES
                  value: "on"
                # Self-Allocate when a match gets its first player: a Ready server (which the
                # autoscaler may delete) never hosts a match someone plays.
                - name: KAPPA_AGONES_ALLOCATE
                  value: first-player
                # Matches per server before the label agones.dev/sdk-kappa-open turns "false"
                # (the allocation selector then stops packing onto it). Size with the CPU below.
                - name: KAPPA_AGONES_MATCHES_PER_SERVER
                  value: "16"
                - name: KAPPA_AGONES_ALLOCATED_IDLE_SECONDS
                  value: "120"
              resources:
                # One core runs the 60 Hz ticks of ~16 busy matches with headroom (a tick of a
                # standard match takes 30–300 µs; see README.md "When to scale out").
                requests:
                  cpu: "1"
                  memory: 256Mi
                limits:
                  cpu: "2"
                  memory: 1Gi
              volumeMounts:
                - name: replays
                  mountPath: /data/replays
              securityContext:
                allowPrivilegeEscalation: false
                readOnlyRootFilesystem: true
                capabilities:
                  drop: ["ALL"]
          volumes:
            # Every game server writes its replays ({id}-{surface}-{seed}.kreplay, unique names)
            # to one shared claim (replays-pvc.yaml). Use an emptyDir instead if replays may be
            # lost with the pod.
            - name: replays
              persistentVolumeClaim:
                claimName: kappa-replays
