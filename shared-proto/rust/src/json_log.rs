//! The JSON form of `MatchLog` (SPEC §9), split from `json` for size: `match_log_to_json`
//! renders one, `with_match_log_from_json` builds one for the duration of a callback.

use serde_json::{Value, json};

use crate::json::{JsonError, from_hex, surface_code_of, surface_name, to_hex};
use crate::list::List;
use crate::matchlog::{LogConfig, LogHash, LogKey, LogOp, LogRecord, MatchLog};

const KIND_NAMES: [&str; 2] = ["wave", "spawn"];

pub(crate) fn match_log_to_json(m: &MatchLog<'_>) -> Value {
    let config = m.config.map(|c| {
        json!({
            "surface": surface_name(c.surface), "flags": c.flags, "lives": c.lives,
            "integrator": c.integrator, "roundTicks": c.round_ticks, "scoreLimit": c.score_limit,
        })
    });
    let records: Vec<Value> = m
        .records
        .iter()
        .map(|r| match r.op {
            LogOp::Join => json!({"tick": r.tick, "slot": r.slot, "op": "join"}),
            LogOp::Leave => json!({"tick": r.tick, "slot": r.slot, "op": "leave"}),
            LogOp::Buttons(b) => {
                json!({"tick": r.tick, "slot": r.slot, "op": "buttons", "buttons": b})
            }
        })
        .collect();
    let keys: Vec<Value> = m
        .keys
        .iter()
        .map(|k| {
            let kind = KIND_NAMES
                .get(usize::from(k.kind).wrapping_sub(1))
                .copied()
                .unwrap_or("spawn");
            json!({"tick": k.tick, "kind": kind, "n": k.n, "key": to_hex(&k.key)})
        })
        .collect();
    let hashes: Vec<Value> = m
        .hashes
        .iter()
        .map(|h| json!({"tick": h.tick, "hash": format!("{:016x}", h.hash)}))
        .collect();
    json!({
        "type": "MatchLog", "from": m.from, "to": m.to, "config": config,
        "records": records, "keys": keys, "hashes": hashes,
    })
}

fn field<'v>(v: &'v Value, k: &str) -> Result<&'v Value, JsonError> {
    v.get(k).ok_or_else(|| format!("missing {k}"))
}

fn int<T: TryFrom<u64>>(v: &Value, k: &str) -> Result<T, JsonError> {
    field(v, k)?
        .as_u64()
        .and_then(|x| T::try_from(x).ok())
        .ok_or_else(|| format!("{k}: not an integer in range"))
}

fn text<'v>(v: &'v Value, k: &str) -> Result<&'v str, JsonError> {
    field(v, k)?
        .as_str()
        .ok_or_else(|| format!("{k}: not a string"))
}

fn items(v: &Value, k: &str) -> Result<Vec<Value>, JsonError> {
    field(v, k)?
        .as_array()
        .cloned()
        .ok_or_else(|| format!("{k}: not an array"))
}

fn record_of(v: &Value) -> Result<LogRecord, JsonError> {
    let op = match text(v, "op")? {
        "join" => LogOp::Join,
        "leave" => LogOp::Leave,
        "buttons" => LogOp::Buttons(int(v, "buttons")?),
        o => return Err(format!("bad op {o}")),
    };
    Ok(LogRecord {
        tick: int(v, "tick")?,
        slot: int(v, "slot")?,
        op,
    })
}

fn key_of(v: &Value) -> Result<LogKey, JsonError> {
    let kind = text(v, "kind")?;
    let kind = KIND_NAMES
        .iter()
        .position(|n| *n == kind)
        .ok_or_else(|| format!("bad key kind {kind}"))?;
    let key: [u8; 32] = from_hex(text(v, "key")?)?
        .try_into()
        .map_err(|_| "key: not 32 bytes".to_owned())?;
    Ok(LogKey {
        tick: int(v, "tick")?,
        kind: u8::try_from(kind + 1).map_err(|e| e.to_string())?,
        n: int(v, "n")?,
        key,
    })
}

fn hash_of(v: &Value) -> Result<LogHash, JsonError> {
    Ok(LogHash {
        tick: int(v, "tick")?,
        hash: u64::from_str_radix(text(v, "hash")?, 16).map_err(|e| format!("hash: {e}"))?,
    })
}

pub(crate) fn with_match_log_from_json<R>(
    v: &Value,
    f: impl FnOnce(&MatchLog<'_>) -> R,
) -> Result<R, JsonError> {
    let config = match field(v, "config")? {
        Value::Null => None,
        c => Some(LogConfig {
            surface: surface_code_of(text(c, "surface")?)?,
            flags: int(c, "flags")?,
            lives: int(c, "lives")?,
            integrator: int(c, "integrator")?,
            round_ticks: int(c, "roundTicks")?,
            score_limit: int(c, "scoreLimit")?,
        }),
    };
    let records = items(v, "records")?
        .iter()
        .map(record_of)
        .collect::<Result<Vec<_>, _>>()?;
    let keys = items(v, "keys")?
        .iter()
        .map(key_of)
        .collect::<Result<Vec<_>, _>>()?;
    let hashes = items(v, "hashes")?
        .iter()
        .map(hash_of)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(f(&MatchLog {
        from: int(v, "from")?,
        to: int(v, "to")?,
        config,
        records: List::from_slice(&records),
        keys: List::from_slice(&keys),
        hashes: List::from_slice(&hashes),
    }))
}
