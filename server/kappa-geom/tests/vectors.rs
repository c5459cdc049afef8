//! Replays `shared-proto/vectors/geometry.json` (the cross-language contract) through this kernel.

use kappa_geom::conformance::{answer, answer_line, compare};
use serde_json::Value;

#[test]
fn replay_shared_vectors() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared-proto/vectors/geometry.json"
    );
    let text = std::fs::read_to_string(path).expect("the vector file exists (make vectors)");
    let file: Value = serde_json::from_str(&text).expect("the vector file is JSON");
    let cases = file["cases"].as_array().expect("cases");
    assert!(cases.len() > 500, "only {} cases", cases.len());
    let mut failures = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let got = match (case.get("query"), case.get("raw").and_then(Value::as_str)) {
            (Some(q), _) => answer(q),
            (None, Some(raw)) => answer_line(raw),
            _ => panic!("case {i} has neither query nor raw"),
        };
        if let Err(e) = compare(&got, &case["answer"]) {
            failures.push(format!("case {i}: {e}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn comparer_rejects_differences() {
    let want: Value =
        serde_json::json!({"d": 1.0, "pose": {"a": [0.5, 0.0], "theta": 3.1, "parity": 1}});
    let ok: Value = serde_json::json!({"d": 1.0 + 1e-14, "pose": {"a": [0.5, 1e-14], "theta": 3.1 - core::f64::consts::TAU, "parity": 1}});
    assert!(compare(&ok, &want).is_ok(), "{:?}", compare(&ok, &want));
    let bad_d: Value =
        serde_json::json!({"d": 1.0 + 1e-11, "pose": {"a": [0.5, 0.0], "theta": 3.1, "parity": 1}});
    assert!(compare(&bad_d, &want).is_err());
    let bad_parity: Value =
        serde_json::json!({"d": 1.0, "pose": {"a": [0.5, 0.0], "theta": 3.1, "parity": 0}});
    assert!(compare(&bad_parity, &want).is_err());
    let error: Value = serde_json::json!({"error": "x"});
    assert!(compare(&error, &want).is_err());
    assert!(compare(&error, &serde_json::json!({"error": "other text"})).is_ok());
}
