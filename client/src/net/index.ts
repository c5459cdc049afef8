/**
 * # The browser's network layer (SPEC §2–§6)
 *
 * What the renderer and UI use: `connect(url, role, name, token?)` → a `NetClient` with
 * `view` (a `MatchView`, view.ts), `ready`, `setButtons`/`press` and `close`; the `session` for
 * the connection state (`status`, `subscribe`), RTT and the rejoin token.
 *
 * ## Layout
 * - `view`       — the `MatchView` interface the renderer reads (no sockets, no bytes).
 * - `reference`  — `Reference`, `RefBody`: an entity's quantized state at its anchor tick.
 * - `predict`    — `Predictor`: dequantization and prediction (mirror of `kappa_net::Predictor`),
 *                  on the geometry kernel (`src/geom`, written in Rust's operation order).
 * - `table`      — `Table`, `Assembler` (mirror of `kappa_net::Assembler`).
 * - `clock`      — RTT (EWMA) and the server-tick estimate.
 * - `transport`  — `Transport`, `TransportSink`, `Dialer`: a connection as the session sees it.
 * - `problem`    — `SessionProblem`: why a session stopped, with the SPEC §5 code names.
 * - `inputs`     — `InputLead`, `InputQueue`: the input lead and the unacknowledged input run.
 * - `session`    — `Session`: the protocol state machine (connect, join, rejoin, messages, pings).
 * - `match-view` — `NetMatchView`: remote entities delayed and blended, own ship predicted.
 * - `delay`      — `defaultDelayTicks`: how far behind the arrival clock remote entities are drawn.
 * - `held`       — `HeldFrames`: frames with no snapshot to interpolate to (the debug hook's).
 * - `gaps`       — `SnapshotGaps`: time between complete tables arriving (p50/p99/max).
 * - `ws`         — the WebSocket transport and `connect` (the only DOM-dependent module).
 *
 * The cross-language proof is `shared-proto/vectors/net.json` (written by `kappa-net-vectors`),
 * replayed by `net-vectors.test.ts`.
 */

export type { ConnectionStateName, EntityKindName, MatchView, ViewConnection, ViewEntity, ViewPlayer } from './view';
export { Predictor, constantsFromWire } from './predict';
export type { MatchConstants, Predicted } from './predict';
export { Assembler, HISTORY, computeTableCrc, describeApplyError, needsKeyframe } from './table';
export type { ApplyError, PushResult, Table } from './table';
export type { RefBody, Reference } from './reference';
export { RttEstimator, ServerClock } from './clock';
export type { Dialer, Transport, TransportSink } from './transport';
export { CODE_NAMES, codeName, describeProblem } from './problem';
export type { SessionProblem } from './problem';
export { DEFAULT_RTT_MS, INPUT_HISTORY_TICKS, INPUT_MARGIN_TICKS, InputLead, InputQueue, LEAD_MAX_SLEW, targetLead } from './inputs';
export type { PendingInput } from './inputs';
export { Session } from './session';
export { MAX_GAPS, SnapshotGaps, quantile } from './gaps';
export type { GapSummary } from './gaps';
export type { BackoffOptions, SessionListener, SessionOptions, SessionState, SessionStatus } from './session';
export { NetMatchView } from './match-view';
export { FEEDBACK_CAPACITY, FeedbackQueue, copyFeedbackEvent, newFeedbackEvent } from './feedback';
export type { FeedbackEvent, FeedbackKind } from './feedback';
export { EventTranslator, KILLED_BY_ROCK, pathLeavesDomain } from './events';
export type { TrackLookup } from './events';
export type { MatchViewOptions } from './match-view';
export { WebSocketTransport, connect, matchSocketUrl } from './ws';
export type { ConnectOptions, NetClient } from './ws';
