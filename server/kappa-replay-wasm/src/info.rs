//! The replay's facts as a small JSON object for the page (written by hand: serde would grow
//! the .wasm for one object): the match config, its length, the markers, the checkpoint
//! interval and the hash check.

use core::fmt::Write;

use crate::engine::{CHECKPOINT_TICKS, Engine};

/// `{"surface":…,"seed":"…","ticks":…,"pvp":…,"friendlyFire":…,"lives":…,"waves":…,
/// "roundTicks":…,"scoreLimit":…,"players":[slots],"checkpointTicks":…,"checkpoints":…,
/// "checks":…,"firstMismatch":tick|null,"markers":[[tick,"kind",a,b],…]}`. The seed is a
/// string of 16 hex digits (u64 does not fit a JSON number).
#[must_use]
pub fn info_json(e: &Engine) -> String {
    let r = e.replay();
    let c = &r.config;
    let mut slots: Vec<u8> = r
        .records
        .iter()
        .filter_map(|rec| match rec.action {
            kappa_sim::replay::Action::Join(p) => Some(p.get()),
            _ => None,
        })
        .collect();
    slots.sort_unstable();
    slots.dedup();
    let v = e.verification();
    let mut s = String::with_capacity(256 + 24 * e.markers().len());
    // Writing to a String cannot fail.
    let _ = write!(
        s,
        "{{\"surface\":\"{}\",\"seed\":\"{:016x}\",\"ticks\":{},\"pvp\":{},\"friendlyFire\":{},\
         \"lives\":{},\"waves\":{},\"roundTicks\":{},\"scoreLimit\":{},\"players\":{:?},\
         \"checkpointTicks\":{},\"checkpoints\":{},\"checks\":{},\"firstMismatch\":{},\"markers\":[",
        c.surface,
        r.seed,
        r.ticks,
        c.pvp,
        c.friendly_fire,
        c.lives,
        c.waves,
        c.round_ticks,
        c.score_limit,
        slots,
        CHECKPOINT_TICKS,
        e.checkpoints(),
        v.checks,
        v.first_mismatch
            .map_or_else(|| "null".to_owned(), |t| t.to_string()),
    );
    for (i, m) in e.markers().iter().enumerate() {
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(s, "{sep}[{},\"{}\",{},{}]", m.tick, m.kind.name(), m.a, m.b);
    }
    s.push_str("]}");
    s
}
