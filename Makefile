# Kappa Arcade — the two commands of README.md are `make run` and `make test`.
# Everything here is a thin wrapper over cargo and npm so that CI (.ci/run) and developers run
# exactly the same steps.

SHELL := /bin/bash
CARGO ?= cargo
NPM ?= npm
BIND ?= 127.0.0.1:8080
# WebTransport (UDP) beside the HTTP port; `make run WT_LISTEN=` turns it off.
WT_LISTEN ?= 127.0.0.1:8443
TARGET_DIR := $(or $(CARGO_TARGET_DIR),target)

.PHONY: run replay deps test lint lint-ts wasm-check test-rust test-ts conformance codegen codegen-check vectors \
        vectors-check bench bench-geom bench-sim bench-net bench-fanout bench-players bench-fps e2e soak soak-10m compose-check \
        node-deps client-build help fuzz fuzz-smoke wasm replay-vectors bench-replay bench-link

help:
	@echo "make run    — build the client and start the server at http://$(BIND)/"
	@echo "make test   — every lint and test (what CI runs)"
	@echo "make bench  — the benchmarks, printing their figures"
	@echo "make replay FILE=x.kreplay — re-run a match's replay and print its final state hash"
	@echo "make deps   — install what make test needs and this machine lacks (tools/ensure-deps.sh)"

## The product: the built client served by the authoritative server. It also builds the replay
## tool the README names (`$(TARGET_DIR)/release/kappa-sim replay FILE`, or `make replay FILE=…`).
run: client-build
	$(CARGO) build --release -q -p kappa-sim --bin kappa-sim
	$(CARGO) run --release -p kappa-server -- --bind $(BIND) --static client/dist $(if $(WT_LISTEN),--wt-listen $(WT_LISTEN))

replay:
	@[ -n "$(FILE)" ] || { echo "usage: make replay FILE=path/to/match.kreplay"; exit 2; }
	$(CARGO) run --release -q -p kappa-sim --bin kappa-sim -- replay $(FILE)

## What the checks need and this machine lacks (apt, rustup, cargo install, npm ci, pip): one
## script, also run by .ci/run; a quick no-op when everything is present.
deps:
	@tools/ensure-deps.sh

node-deps:
	@tools/ensure-deps.sh node

client-build: node-deps wasm
	$(NPM) run -s build -w client

## The replay viewer's engine (server/kappa-replay-wasm) as WebAssembly, copied where Vite
## serves it (client/public/, not committed). Profile `wasm`: release speed, LTO, no debug info.
WASM_OUT := $(TARGET_DIR)/wasm32-unknown-unknown/wasm/kappa_replay_wasm.wasm
wasm:
	$(CARGO) build -q -p kappa-replay-wasm --lib --target wasm32-unknown-unknown --profile wasm
	@mkdir -p client/public
	cp $(WASM_OUT) client/public/kappa-replay.wasm
	@echo "kappa-replay.wasm: $$(wc -c < client/public/kappa-replay.wasm) bytes, $$(gzip -9c client/public/kappa-replay.wasm | wc -c) gzipped"

## Three bot matches (one per surface) recorded by the native kappa-sim and their hash every
## second by the native re-run (kappa-replay-hashes): what the WASM engine's bit-exactness test
## (client/src/replay/engine.node.test.ts) compares with.
REPLAY_VECTORS := $(TARGET_DIR)/replay-vectors
replay-vectors:
	$(CARGO) build --release -q -p kappa-sim --bin kappa-sim
	$(CARGO) build --release -q -p kappa-replay-wasm --bin kappa-replay-hashes
	@mkdir -p $(REPLAY_VECTORS)
	for s in torus elliptic genus2; do \
	  $(TARGET_DIR)/release/kappa-sim run --surface $$s --seed 7 --ticks 3600 --bots 4 --record $(REPLAY_VECTORS)/$$s.kreplay > /dev/null || exit 1; \
	done
	$(TARGET_DIR)/release/kappa-replay-hashes $(REPLAY_VECTORS)/torus.kreplay $(REPLAY_VECTORS)/elliptic.kreplay $(REPLAY_VECTORS)/genus2.kreplay > $(REPLAY_VECTORS)/hashes.jsonl

## Every check, in the order that fails fastest.
test: deps lint wasm-check codegen-check vectors-check test-rust test-ts conformance e2e fuzz-smoke compose-check soak
	@echo "make test: all checks passed"

lint: node-deps lint-ts
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -q -- -D warnings
	$(CARGO) clippy --all-targets -q -p kappa-server --features agones -- -D warnings
	$(NPM) run -s typecheck -w client
	$(NPM) run -s typecheck -w shared-proto/ts

## ESLint (eslint.config.mjs): typescript-eslint's recommended rules and no import cycles, over
## client/, shared-proto/ts/ and tests/.
lint-ts: node-deps
	$(NPM) run -s lint

## The simulation and the codec build for the browser (the replay viewer runs the sim there).
wasm-check:
	$(CARGO) build -q -p kappa-sim -p kappa-proto --target wasm32-unknown-unknown
	$(CARGO) build -q -p kappa-replay-wasm --lib --target wasm32-unknown-unknown

test-rust:
	$(CARGO) test --workspace -q
	$(CARGO) test -q -p kappa-server --features agones --test agones
	bash tests/agones/validate.sh

test-ts: node-deps wasm replay-vectors
	$(NPM) test -s -w client
	$(NPM) test -s -w shared-proto/ts

## The browser tests: Debian's Chromium (headless, SwiftShader WebGL2) against the real server
## (link.spec.mts: over the link emulator, kappa-link, which needs root and /dev/net/tun).
e2e: client-build
	$(CARGO) build --release -q -p kappa-server -p kappa-sim -p kappa-link
	$(NPM) run -s e2e -w client

## A 60-second soak of the real server with bots (report and chart in target/soak). The CI
## machine shares its two cores with the build, so the timing bound here is loose (0.5 % of
## ticks may start late and catch up); the 10-minute figures with 0 overruns come from
## `make soak-10m` on a quiet machine. Desyncs, disconnects, protocol errors, panics and RSS
## growth are strict. The warm-up is half the run: in 60 s the server's memory still steps up
## as the waves grow and the replays' input logs fill (7.1 → 7.45 MiB from 15 s to 60 s in one
## CI run, 4.8 % against the 5 % bound; the 10-minute runs plateau at 2.3 %).
SOAK_FLAGS ?= --max-overruns 54 --warmup 30s
soak:
	$(CARGO) build --release -q -p kappa-server -p kappa-bot
	$(TARGET_DIR)/release/kappa-soak --matches 3 --bots-per-match 4 --spectators 8 --duration 60s --surface all --pvp --round-seconds 12 --min-rounds 2 --out target/soak $(SOAK_FLAGS)
soak-10m:
	$(CARGO) build --release -q -p kappa-server -p kappa-bot
	$(TARGET_DIR)/release/kappa-soak --matches 25 --bots-per-match 8 --duration 10m --surface all --out target/soak-10m

## The compose file validates offline (Debian's docker-compose 1.29; no Docker engine here).
compose-check:
	bash tests/compose/validate.sh

## Both kernels answer the shared vector file through their real processes.
conformance: node-deps
	$(CARGO) build --release -q -p kappa-geom --bin kappa-geom-conformance
	$(NPM) exec -w client -- tsx ../tests/conformance/geometry-processes.mts

## Generated files (one home per constant and per piece of game content): write, or check that
## they are current.
codegen:
	$(CARGO) run -q -p kappa-geom --bin kappa-geom-codegen
	$(CARGO) run -q -p kappa-proto --bin kappa-proto-codegen
	$(CARGO) run -q -p kappa-net --bin kappa-net-codegen
codegen-check:
	$(CARGO) run -q -p kappa-geom --bin kappa-geom-codegen -- --check
	$(CARGO) run -q -p kappa-proto --bin kappa-proto-codegen -- --check
	$(CARGO) run -q -p kappa-net --bin kappa-net-codegen -- --check
vectors:
	$(CARGO) run --release -q -p kappa-geom --bin kappa-geom-vectors -- shared-proto/vectors/geometry.json
	$(CARGO) run -q -p kappa-proto --bin kappa-proto-vectors -- shared-proto/vectors/proto.json --corpus shared-proto/rust/fuzz/corpus
	$(CARGO) run --release -q -p kappa-net --bin kappa-net-vectors -- shared-proto/vectors/net.json
vectors-check:
	$(CARGO) run --release -q -p kappa-geom --bin kappa-geom-vectors -- --check shared-proto/vectors/geometry.json
	$(CARGO) run -q -p kappa-proto --bin kappa-proto-vectors -- --check shared-proto/vectors/proto.json
	$(CARGO) run --release -q -p kappa-net --bin kappa-net-vectors -- --check shared-proto/vectors/net.json

## Fuzzing (nightly + cargo-fuzz): every decoder of outside bytes, the connection state
## machine and the replay reader. `fuzz-smoke` (20 000 runs each) is part of `make test`;
## `make fuzz FUZZ_RUNS=10000000` does the long runs.
FUZZ_RUNS ?= 10000000
fuzz:
	RUNS=$(FUZZ_RUNS) tests/fuzz/run.sh
fuzz-smoke:
	tests/fuzz/run.sh

## Benchmarks (figures, never assertions).
bench: bench-geom bench-sim bench-net bench-fanout bench-players bench-fps bench-replay

bench-geom:
	$(CARGO) bench -p kappa-geom --bench geom
bench-sim:
	$(CARGO) bench -p kappa-sim --bench tick
	$(CARGO) bench -p kappa-sim --bench integrators
bench-net:
	$(CARGO) bench -p kappa-net --bench bandwidth
## Spectators (bench-fanout) and players (bench-players) one server core keeps, over WebSocket
## and WebTransport in the same run (`FANOUT_FLAGS`/`PLAYERS_FLAGS`, e.g. `--transport ws 500`).
bench-fanout:
	$(CARGO) bench -p kappa-server --bench fanout -- --transport both $(FANOUT_FLAGS)
bench-players:
	$(CARGO) bench -p kappa-server --bench players -- --transport both $(PLAYERS_FLAGS)
bench-fps: client-build
	$(NPM) run -s bench:fps -w client
## The replay engine: re-simulation ticks/s natively, in Node and in Chromium (WASM), a 10-minute
## match from the start, seeks, the .wasm's size (tests/e2e/bench-replay.mts).
bench-replay: wasm
	$(CARGO) build --release -q -p kappa-sim --bin kappa-sim
	$(NPM) run -s bench:replay -w client

## The standard match over emulated links (server/kappa-link; needs root and /dev/net/tun): the
## grid RTT 20/100/200 ms × loss 0/1/2/5 % × jitter 0/10 ms per transport (ws and wt), a short
## cell each, bots and one headless Chromium player per cell (tests/e2e/link-player.mts; needs
## the built client: `make client-build`). Chromium renders on SwiftShader and costs about a
## core: the server and the bots run under that load. Prints a table and writes
## target/bench-link/report.json and gap-p99.svg. Loads the machine for about 25 minutes: not part of `make bench` or `make test`.
## LINK_FLAGS adds options and restricts the grid (`--rtt 100ms`, `--loss 0.02`, `--transport ws`,
## `--browser off` for a quick bots-only grid, `--duration 10s`, …; `kappa-bench-link --help`).
LINK_FLAGS ?=
bench-link:
	$(CARGO) build --release -q -p kappa-server -p kappa-bot
	$(TARGET_DIR)/release/kappa-bench-link --out target/bench-link $(LINK_FLAGS)
