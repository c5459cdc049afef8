//! The replay's facts as small JSON values for the page (written by hand: serde would grow
//! the .wasm for two values): [`info_json`], the match config, its length, the markers, the
//! checkpoint interval and the hash check; [`names_json`], the players' recorded names.

use core::fmt::Write;

use crate::engine::{CHECKPOINT_TICKS, Engine};

/// `{"surface":…,"seed":"…","ticks":…,"pvp":…,"friendlyFire":…,"lives":…,"waves":…,
/// "roundTicks":…,"scoreLimit":…,"players":[slots],"checkpointTicks":…,"checkpoints":…,
/// "checks":…,"firstMismatch":tick|null,"live":bool,"markers":[[tick,"kind",a,b],…]}`
/// (`live`: a spectator's live log, whose `ticks` grow with `kr_extend`). The seed is a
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
         \"checkpointTicks\":{},\"checkpoints\":{},\"checks\":{},\"firstMismatch\":{},\"live\":{},\"markers\":[",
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
        e.is_live(),
    );
    for (i, m) in e.markers().iter().enumerate() {
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(s, "{sep}[{},\"{}\",{},{}]", m.tick, m.kind.name(), m.a, m.b);
    }
    s.push_str("]}");
    s
}

/// The replay's name records in file order, `[[tick,slot,"name"],…]` (each name from its tick
/// on, for the slot's player; `[]` for a version 3 file or a live log).
#[must_use]
pub fn names_json(e: &Engine) -> String {
    let names = &e.replay().names;
    let mut s = String::with_capacity(2 + names.len() * 24);
    s.push('[');
    for (i, n) in names.iter().enumerate() {
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(s, "{sep}[{},{},", n.tick, n.player.get());
        push_json_string(&mut s, &n.name);
        s.push(']');
    }
    s.push(']');
    s
}

/// `text` as a JSON string (quotes, backslashes and control characters escaped).
fn push_json_string(s: &mut String, text: &str) {
    s.push('"');
    for c in text.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            c if u32::from(c) < 0x20 => {
                let _ = write!(s, "\\u{:04x}", u32::from(c));
            }
            c => s.push(c),
        }
    }
    s.push('"');
}

#[cfg(test)]
mod tests {
    use super::push_json_string;

    #[test]
    fn names_are_json_strings() {
        let mut s = String::new();
        push_json_string(&mut s, "a\"b\\c\u{1}é");
        assert_eq!(s, r#""a\"b\\c\u0001é""#);
    }
}
