//! Replays `shared-proto/vectors/proto.json` (the TypeScript suite replays the same file), and
//! checks that the file is what the generator writes now.

use kappa_proto::json::{
    client_msg_to_json, decode_error_of, from_hex, server_msg_to_json, with_client_msg_from_json,
    with_server_msg_from_json,
};
use kappa_proto::{ClientMsg, DecodeError, ServerMsg};
use serde_json::Value;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../vectors/proto.json");

fn cases() -> Vec<Value> {
    let text = std::fs::read_to_string(FILE).expect("vector file (run `make vectors`)");
    let v: Value = serde_json::from_str(&text).expect("JSON");
    v["cases"].as_array().expect("cases").clone()
}

fn decode(dir: &str, bytes: &[u8]) -> Result<Value, DecodeError> {
    match dir {
        "client" => ClientMsg::decode(bytes).map(|m| client_msg_to_json(&m)),
        _ => ServerMsg::decode(bytes).map(|m| server_msg_to_json(&m)),
    }
}

#[test]
fn every_vector_replays_byte_for_byte() {
    let cases = cases();
    assert!(cases.len() > 100, "{} cases", cases.len());
    for c in &cases {
        let name = c["name"].as_str().unwrap();
        let dir = c["direction"].as_str().unwrap();
        let bytes = from_hex(c["hex"].as_str().unwrap()).unwrap();
        if let Some(err) = c.get("error") {
            let want = decode_error_of(err.as_str().unwrap()).unwrap();
            assert_eq!(decode(dir, &bytes).err(), Some(want), "{name}");
            continue;
        }
        let message = &c["message"];
        assert_eq!(decode(dir, &bytes).as_ref(), Ok(message), "{name}: decode");
        let encoded = match dir {
            "client" => with_client_msg_from_json(message, |m| m.encode_vec()),
            _ => with_server_msg_from_json(message, |m| m.encode_vec()),
        }
        .unwrap();
        assert_eq!(encoded.as_ref(), Ok(&bytes), "{name}: encode");
    }
}

#[test]
fn every_prefix_is_truncated_and_every_suffix_trailing() {
    for c in cases().iter().filter(|c| c.get("message").is_some()) {
        let name = c["name"].as_str().unwrap();
        let dir = c["direction"].as_str().unwrap();
        let bytes = from_hex(c["hex"].as_str().unwrap()).unwrap();
        for n in 0..bytes.len() {
            assert_eq!(
                decode(dir, &bytes[..n]).err(),
                Some(DecodeError::Truncated),
                "{name}[..{n}]"
            );
        }
        for extra in [0u8, 1, 0xFF] {
            let mut longer = bytes.clone();
            longer.push(extra);
            assert_eq!(
                decode(dir, &longer).err(),
                Some(DecodeError::TrailingBytes),
                "{name} + {extra}"
            );
        }
    }
}

#[test]
fn every_message_type_and_error_is_covered() {
    let cases = cases();
    let mut types: Vec<String> = cases
        .iter()
        .filter_map(|c| {
            c.get("message")
                .map(|m| m["type"].as_str().unwrap().to_owned())
        })
        .collect();
    types.sort();
    types.dedup();
    assert_eq!(types.len(), 12, "{types:?}");
    for e in DecodeError::ALL {
        assert!(
            cases
                .iter()
                .any(|c| c.get("error").and_then(Value::as_str) == Some(e.name())),
            "no vector gives {}",
            e.name()
        );
    }
}

#[test]
fn vector_file_is_current() {
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_kappa-proto-vectors"))
        .args(["--check", FILE])
        .status()
        .expect("run kappa-proto-vectors");
    assert!(status.success(), "{FILE} is stale: run `make vectors`");
}
