# Kappa Arcade: the server, and an optional soak against it.
#
#   docker compose up --build -d                 # the game at http://127.0.0.1:8080/
#   docker compose --profile bots run --rm bots  # a 60-second kappa-soak; report in the soak volume
#
# Validated in CI without a Docker engine by tests/compose/validate.sh (docker-compose config).
# No top-level `name:` (Debian's docker-compose 1.29 rejects it): the project name is the folder's.

services:
  server:
    build:
      context: .
      dockerfile: Dockerfile
    image: kappa-arcade:latest
    # The image's default command: --bind 0.0.0.0:8080 --static /app/client --data-dir /data/replays
    environment:
      RUST_LOG: info
    ports:
      # Published on the host's loopback only; put a TLS proxy in front to expose it.
      - "127.0.0.1:8080:8080"
    volumes:
      - replays:/data/replays
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/healthz"]
      interval: 5s
      timeout: 2s
      retries: 3
      start_period: 5s
    # SIGTERM drains (kicks, replays, exit 0); give it more than Docker's default 10 s.
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped

  bots:
    image: kappa-arcade:latest
    profiles: ["bots"]
    depends_on:
      server:
        condition: service_healthy
    entrypoint: ["kappa-soak"]
    # Against the running server: no RSS or SIGTERM checks (it is not our child); desyncs are
    # checked from the shared replay volume once the matches end (the server's
    # --empty-match-timeout, 60 s, after the bots leave).
    command:
      - "--server"
      - "http://server:8080"
      - "--matches"
      - "3"
      - "--bots-per-match"
      - "4"
      - "--spectators"
      - "8"
      - "--duration"
      - "60s"
      - "--surface"
      - "all"
      - "--replay-dir"
      - "/data/replays"
      - "--replay-wait"
      - "120s"
      - "--out"
      - "/data/soak"
    volumes:
      - replays:/data/replays:ro
      - soak:/data/soak
    restart: "no"

volumes:
  replays:
  soak:
