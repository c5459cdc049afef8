//! The module's `extern "C"` ABI (what `client/src/replay/engine.ts` calls). Bytes cross in
//! buffers this module owns, so no raw pointer is ever dereferenced here: the page asks for an
//! input buffer of `n` bytes (`kr_input`), writes the replay into the module's memory at the
//! address returned and calls `kr_open(n)`; results that are bytes (messages, JSON, an error)
//! land in the output buffer, read at `kr_out_ptr()` for the length the call returned.
//! Engines are numbered handles (≥ 0); negative returns are errors (text: `kr_error`).
//!
//! The module's state lives in a thread-local (the module is single-threaded). The lint
//! `unsafe_code` fires on `#[unsafe(no_mangle)]`, the only unsafe thing here.
#![allow(unsafe_code)]

use std::cell::RefCell;

use crate::engine::{Engine, OpenError};
use crate::info::{info_json, names_json};

#[derive(Default)]
struct State {
    engines: Vec<Option<Engine>>,
    input: Vec<u8>,
    output: Vec<u8>,
    error: String,
}

thread_local! {
    static STATE: RefCell<State> = RefCell::new(State::default());
}

fn with<R>(f: impl FnOnce(&mut State) -> R) -> R {
    STATE.with(|s| f(&mut s.borrow_mut()))
}

fn engine<R>(h: i32, f: impl FnOnce(&mut Engine) -> R) -> Option<R> {
    with(|s| {
        usize::try_from(h)
            .ok()
            .and_then(|i| s.engines.get_mut(i))
            .and_then(Option::as_mut)
            .map(f)
    })
}

/// Make room for `len` input bytes; returns their address in the module's memory.
#[unsafe(no_mangle)]
pub extern "C" fn kr_input(len: u32) -> usize {
    with(|s| {
        s.input.clear();
        s.input.resize(len as usize, 0);
        s.input.as_mut_ptr() as usize
    })
}

/// The output buffer's address (valid until the next call).
#[unsafe(no_mangle)]
pub extern "C" fn kr_out_ptr() -> usize {
    with(|s| s.output.as_ptr() as usize)
}

/// Open the replay in the first `len` bytes of the input buffer: a handle, or −1 (the reason:
/// [`kr_error`]).
#[unsafe(no_mangle)]
pub extern "C" fn kr_open(len: u32) -> i32 {
    open_with(len, Engine::open)
}

/// Open a spectator's live log ("KLIVELOG" bytes) in the first `len` bytes of the input
/// buffer: a handle of the same API, or −1 (the reason: [`kr_error`]).
#[unsafe(no_mangle)]
pub extern "C" fn kr_open_live(len: u32) -> i32 {
    open_with(len, Engine::open_live)
}

/// Give live engine `h` its log again with more ticks (the whole "KLIVELOG" bytes so far, in
/// the first `len` bytes of the input buffer): returns the ticks now covered, or −1 (the
/// reason: [`kr_error`]; the engine is unchanged).
#[unsafe(no_mangle)]
pub extern "C" fn kr_extend(h: i32, len: u32) -> i32 {
    let input = with(|s| {
        let n = (len as usize).min(s.input.len());
        s.input.truncate(n);
        std::mem::take(&mut s.input)
    });
    match engine(h, |e| e.extend(&input)) {
        Some(Ok(to)) => i32::try_from(to).unwrap_or(i32::MAX),
        Some(Err(e)) => with(|s| {
            s.error = e.0;
            -1
        }),
        None => with(|s| {
            s.error = "no such engine".into();
            -1
        }),
    }
}

fn open_with(len: u32, open: impl FnOnce(&[u8]) -> Result<Engine, OpenError>) -> i32 {
    with(|s| {
        let n = (len as usize).min(s.input.len());
        match open(&s.input[..n]) {
            Ok(e) => {
                s.input = Vec::new();
                let slot = s.engines.iter().position(Option::is_none);
                let i = match slot {
                    Some(i) => {
                        s.engines[i] = Some(e);
                        i
                    }
                    None => {
                        s.engines.push(Some(e));
                        s.engines.len() - 1
                    }
                };
                i32::try_from(i).unwrap_or(-1)
            }
            Err(e) => {
                s.error = e.0;
                -1
            }
        }
    })
}

/// The last error's text into the output buffer; returns its length.
#[unsafe(no_mangle)]
pub extern "C" fn kr_error() -> u32 {
    with(|s| {
        s.output = s.error.clone().into_bytes();
        s.output.len() as u32
    })
}

/// Close an engine (its memory is freed).
#[unsafe(no_mangle)]
pub extern "C" fn kr_close(h: i32) {
    with(|s| {
        if let Some(e) = usize::try_from(h).ok().and_then(|i| s.engines.get_mut(i)) {
            *e = None;
        }
    });
}

/// Step up to `n` ticks; returns the ticks stepped (−1: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_step(h: i32, n: u32) -> i32 {
    engine(h, |e| {
        i32::try_from(e.step(u64::from(n))).unwrap_or(i32::MAX)
    })
    .unwrap_or(-1)
}

/// Step up to `n` ticks without building messages (`Engine::run`); returns the ticks stepped
/// (−1: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_run(h: i32, n: u32) -> i32 {
    engine(h, |e| {
        i32::try_from(e.run(u64::from(n))).unwrap_or(i32::MAX)
    })
    .unwrap_or(-1)
}

/// Stand at `tick` (clamped to the end); returns the tick (−1: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_seek(h: i32, tick: u32) -> i32 {
    engine(h, |e| {
        e.seek(u64::from(tick));
        i32::try_from(e.tick()).unwrap_or(i32::MAX)
    })
    .unwrap_or(-1)
}

/// The current tick (−1: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_tick(h: i32) -> i32 {
    engine(h, |e| i32::try_from(e.tick()).unwrap_or(i32::MAX)).unwrap_or(-1)
}

/// The state hash now (0: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_hash(h: i32) -> u64 {
    engine(h, |e| e.state_hash()).unwrap_or(0)
}

/// The queued messages into the output buffer, each as a 4-byte little-endian length and its
/// bytes; returns the total length (−1: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_messages(h: i32) -> i32 {
    let Some(msgs) = engine(h, Engine::take_messages) else {
        return -1;
    };
    with(|s| {
        s.output.clear();
        for m in &msgs {
            s.output
                .extend_from_slice(&u32::try_from(m.len()).unwrap_or(0).to_le_bytes());
            s.output.extend_from_slice(m);
        }
        i32::try_from(s.output.len()).unwrap_or(-1)
    })
}

/// The replay's facts (`info::info_json`) into the output buffer; returns the length (−1: no
/// such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_info(h: i32) -> i32 {
    let Some(json) = engine(h, |e| info_json(e)) else {
        return -1;
    };
    with(|s| {
        s.output = json.into_bytes();
        i32::try_from(s.output.len()).unwrap_or(-1)
    })
}

/// The players' recorded names (`info::names_json`: `[[tick,slot,"name"],…]`) into the output
/// buffer; returns the length (−1: no such engine).
#[unsafe(no_mangle)]
pub extern "C" fn kr_names(h: i32) -> i32 {
    let Some(json) = engine(h, |e| names_json(e)) else {
        return -1;
    };
    with(|s| {
        s.output = json.into_bytes();
        i32::try_from(s.output.len()).unwrap_or(-1)
    })
}
