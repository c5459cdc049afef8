# Kappa Arcade server image: the built client served by the authoritative server.
#
#   docker compose up --build          # http://127.0.0.1:8080/
#   docker compose --profile bots up   # plus a 60-second kappa-soak against it
#
# Each build step is the command the README and the Makefile use (`npm ci`, `npm run build -w
# client`, `cargo build --release -p kappa-server`), so the image builds what CI tests.

# --- 1. The browser client (Node 20) ------------------------------------------------------------
FROM node:20-bookworm-slim AS client
WORKDIR /src
# Manifests first: the dependency layer is cached until they change.
COPY package.json package-lock.json ./
COPY client/package.json client/
COPY shared-proto/ts/package.json shared-proto/ts/
RUN npm ci --no-audit --no-fund
COPY client client
COPY shared-proto/ts shared-proto/ts
COPY shaders shaders
RUN npm run build -w client

# --- 2. The server and the soak tool (Rust) -----------------------------------------------------
# `--build-arg FEATURES=agones` builds the Agones image (deploy/agones/README.md): the same server
# plus the SDK client, whose gRPC code generation needs protoc.
FROM rust:1.90-bookworm AS server
ARG FEATURES=""
WORKDIR /src
RUN if [ -n "$FEATURES" ]; then \
      apt-get update && apt-get install -y --no-install-recommends protobuf-compiler \
      && rm -rf /var/lib/apt/lists/*; \
    fi
COPY Cargo.toml Cargo.lock ./
COPY server server
COPY shared-proto shared-proto
RUN cargo build --release --locked -p kappa-server ${FEATURES:+--features "$FEATURES"} \
 && cargo build --release --locked -p kappa-bot --bin kappa-soak
# The replay viewer's engine (`make wasm`): the simulation as WebAssembly, served with the client.
RUN rustup target add wasm32-unknown-unknown \
 && cargo build --locked -p kappa-replay-wasm --lib --target wasm32-unknown-unknown --profile wasm

# --- 3. The runtime: small, non-root ------------------------------------------------------------
FROM debian:bookworm-slim
# curl answers the healthcheck; ca-certificates keeps it honest if it ever probes https.
RUN apt-get update \
 && apt-get install -y --no-install-recommends curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /app --shell /usr/sbin/nologin kappa \
 && mkdir -p /app /data/replays /data/soak \
 && chown kappa:kappa /data/replays /data/soak
COPY --from=server /src/target/release/kappa-server /usr/local/bin/kappa-server
COPY --from=server /src/target/release/kappa-soak /usr/local/bin/kappa-soak
COPY --from=client /src/client/dist /app/client
COPY --from=server /src/target/wasm32-unknown-unknown/wasm/kappa_replay_wasm.wasm /app/client/kappa-replay.wasm
USER kappa
WORKDIR /app
# Finished matches write their replays here (a named volume in docker-compose.yml).
VOLUME ["/data/replays"]
EXPOSE 8080
# Agones' health model: probe every 5 s, unhealthy after 3 failures.
HEALTHCHECK --interval=5s --timeout=2s --start-period=5s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
# SIGTERM drains: refuse joins, kick everyone, write every replay, exit 0.
STOPSIGNAL SIGTERM
ENTRYPOINT ["kappa-server"]
# Inside the container the server binds every interface; docker-compose.yml publishes it on the
# host's loopback only.
CMD ["--bind", "0.0.0.0:8080", "--static", "/app/client", "--data-dir", "/data/replays"]
