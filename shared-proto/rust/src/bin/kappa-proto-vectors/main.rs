//! Generates the cross-language protocol vectors (`shared-proto/vectors/proto.json`): messages
//! with their exact bytes and JSON form (SPEC §9), and malformed bytes with the error each must
//! give. Both codecs' test suites replay the file.
//!
//! Run with (from the repository root)
//! ```text
//! cargo run -q -p kappa-proto --bin kappa-proto-vectors -- shared-proto/vectors/proto.json
//! cargo run -q -p kappa-proto --bin kappa-proto-vectors -- --check shared-proto/vectors/proto.json
//! cargo run -q -p kappa-proto --bin kappa-proto-vectors -- --corpus shared-proto/rust/fuzz/corpus
//! ```
//! Every case is fixed (no clock, a seeded generator), so the file changes only when the codec
//! does. The generator checks each case as it goes: a message must decode to itself and its
//! JSON must encode back to the same bytes; a malformed case must give exactly its error.
//!
//! - `main.rs`: the command line, the checks and the file's text.
//! - `cases.rs`: the cases, as tables: valid messages in file order, then malformed bytes, each
//!   a name, a direction, a [`recipe::Recipe`] and the error it must give.
//! - `recipe.rs`: how a recipe makes bytes (edits of a valid message, hand-written bit streams).

use std::fmt::Write as _;
use std::process::ExitCode;

use kappa_proto::json::{
    client_msg_to_json, server_msg_to_json, to_hex, with_client_msg_from_json,
    with_server_msg_from_json,
};
use kappa_proto::{ClientMsg, DecodeError, ServerMsg};
use serde_json::{Value, json};

mod cases;
mod events;
mod log_cases;
mod recipe;

const COMMAND: &str =
    "cargo run -q -p kappa-proto --bin kappa-proto-vectors -- shared-proto/vectors/proto.json";

/// A message's direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dir {
    /// Client → server.
    Client,
    /// Server → client.
    Server,
}

impl Dir {
    const fn as_str(self) -> &'static str {
        match self {
            Self::Client => "client",
            Self::Server => "server",
        }
    }
}

/// One entry of the file.
struct Case {
    name: String,
    dir: Dir,
    bytes: Vec<u8>,
    /// The JSON form (valid cases) or the error (malformed ones).
    outcome: Result<Value, DecodeError>,
}

/// The cases so far, and every check that failed.
#[derive(Default)]
struct Cases {
    list: Vec<Case>,
    problems: Vec<String>,
}

impl Cases {
    fn client(&mut self, name: &str, m: &ClientMsg<'_>) {
        let bytes = match m.encode_vec() {
            Ok(b) => b,
            Err(e) => return self.problems.push(format!("{name}: encode: {e}")),
        };
        let json = client_msg_to_json(m);
        match ClientMsg::decode(&bytes) {
            Ok(d) if d == *m => {}
            other => self.problems.push(format!("{name}: decodes to {other:?}")),
        }
        match with_client_msg_from_json(&json, |m| m.encode_vec()) {
            Ok(Ok(b)) if b == bytes => {}
            other => self
                .problems
                .push(format!("{name}: JSON re-encodes to {other:?}")),
        }
        self.list.push(Case {
            name: name.to_owned(),
            dir: Dir::Client,
            bytes,
            outcome: Ok(json),
        });
    }

    fn server(&mut self, name: &str, m: &ServerMsg<'_>) {
        let bytes = match m.encode_vec() {
            Ok(b) => b,
            Err(e) => return self.problems.push(format!("{name}: encode: {e}")),
        };
        self.server_bytes(name, bytes, Some(m));
    }

    fn server_bytes(&mut self, name: &str, bytes: Vec<u8>, expect: Option<&ServerMsg<'_>>) {
        let json = match ServerMsg::decode(&bytes) {
            Ok(d) => {
                if expect.is_some_and(|m| *m != d) {
                    self.problems
                        .push(format!("{name}: decodes to another message"));
                }
                server_msg_to_json(&d)
            }
            Err(e) => return self.problems.push(format!("{name}: decode: {e}")),
        };
        match with_server_msg_from_json(&json, |m| m.encode_vec()) {
            Ok(Ok(b)) if b == bytes => {}
            other => self
                .problems
                .push(format!("{name}: JSON re-encodes to {other:?}")),
        }
        self.list.push(Case {
            name: name.to_owned(),
            dir: Dir::Server,
            bytes,
            outcome: Ok(json),
        });
    }

    fn bad(&mut self, name: &str, dir: Dir, bytes: Vec<u8>, err: DecodeError) {
        let got = match dir {
            Dir::Client => ClientMsg::decode(&bytes).err(),
            Dir::Server => ServerMsg::decode(&bytes).err(),
        };
        if got != Some(err) {
            self.problems
                .push(format!("{name}: expected {err:?}, got {got:?}"));
        }
        self.list.push(Case {
            name: name.to_owned(),
            dir,
            bytes,
            outcome: Err(err),
        });
    }

    fn render(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{{\n  \"generated_by\": {},\n  \"cases\": [",
            json!(COMMAND)
        );
        for (i, c) in self.list.iter().enumerate() {
            let mut v =
                json!({"name": c.name, "direction": c.dir.as_str(), "hex": to_hex(&c.bytes)});
            match &c.outcome {
                Ok(m) => v["message"] = m.clone(),
                Err(e) => v["error"] = json!(e.name()),
            }
            let comma = if i + 1 < self.list.len() { "," } else { "" };
            let _ = writeln!(o, "    {v}{comma}");
        }
        o.push_str("  ]\n}\n");
        o
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let check = args.iter().any(|a| a == "--check");
    let corpus = args
        .iter()
        .position(|a| a == "--corpus")
        .and_then(|i| args.get(i + 1));
    let path = args
        .iter()
        .enumerate()
        .find(|(i, a)| !a.starts_with("--") && (*i == 0 || args[i - 1] != "--corpus"))
        .map(|(_, a)| a.clone());
    let cases = cases::build();
    if !cases.problems.is_empty() {
        for p in &cases.problems {
            eprintln!("kappa-proto-vectors: {p}");
        }
        return ExitCode::FAILURE;
    }
    if let Some(dir) = corpus {
        // Seeds: valid cases for every target, malformed ones too (they steer the fuzzer to
        // the error paths).
        for c in &cases.list {
            let targets: &[&str] = match c.dir {
                Dir::Client => &["client_msg", "roundtrip"],
                Dir::Server => &["server_msg", "roundtrip"],
            };
            // The match_log target takes the body after the type byte.
            let log = (c.dir == Dir::Server
                && c.bytes.first() == Some(&kappa_proto::consts::MSG_MATCH_LOG))
            .then_some("match_log");
            for t in targets.iter().copied().chain(log) {
                let body = if t == "match_log" {
                    &c.bytes[1..]
                } else {
                    &c.bytes[..]
                };
                let d = std::path::Path::new(dir).join(t);
                let written = std::fs::create_dir_all(&d)
                    .and_then(|()| std::fs::write(d.join(&c.name), body));
                if let Err(e) = written {
                    eprintln!("kappa-proto-vectors: {}: {e}", d.display());
                    return ExitCode::FAILURE;
                }
            }
        }
    }
    let Some(path) = path else {
        if corpus.is_some() {
            return ExitCode::SUCCESS;
        }
        eprintln!("usage: kappa-proto-vectors [--check] FILE [--corpus DIR]");
        return ExitCode::FAILURE;
    };
    let text = cases.render();
    if check {
        match std::fs::read_to_string(&path) {
            Ok(old) if old == text => ExitCode::SUCCESS,
            Ok(_) => {
                eprintln!("kappa-proto-vectors: {path} is stale: run `make vectors`");
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!("kappa-proto-vectors: {path}: {e}");
                ExitCode::FAILURE
            }
        }
    } else if let Err(e) = std::fs::write(&path, text) {
        eprintln!("kappa-proto-vectors: {path}: {e}");
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
