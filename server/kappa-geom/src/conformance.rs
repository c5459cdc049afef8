//! The JSON-lines query interface that the Rust and TypeScript kernels both answer
//! (`shared-proto/GEOMETRY-CONFORMANCE.md`). [`answer_line`] never panics: anything malformed is
//! an `{"error": …}` answer.

use serde_json::{Map, Value, json};

use crate::complex::{Complex, c};
use crate::construct::{geodesic_circle, midpoint};
use crate::isometry::{Isometry, Parity};
use crate::kappa::Kappa;
use crate::lie::{Twist, log};
use crate::surface::SurfaceKind;

type Res<T> = Result<T, String>;

/// Answer one query line (already known not to be blank).
#[must_use]
pub fn answer_line(line: &str) -> Value {
    match serde_json::from_str::<Value>(line) {
        Ok(q) => answer(&q),
        Err(e) => json!({ "error": format!("not JSON: {e}") }),
    }
}

/// Answer one parsed query.
#[must_use]
pub fn answer(q: &Value) -> Value {
    match dispatch(q) {
        Ok(v) => v,
        Err(e) => json!({ "error": e }),
    }
}

fn dispatch(q: &Value) -> Res<Value> {
    let obj = q.as_object().ok_or("query is not a JSON object")?;
    let op = obj
        .get("op")
        .and_then(Value::as_str)
        .ok_or("missing string field \"op\"")?;
    match op {
        "distance" => {
            let k = kappa(obj)?;
            let z1 = point(obj, "z1", k)?;
            let z2 = point(obj, "z2", k)?;
            Ok(json!({ "d": finite(k.distance(z1, z2))? }))
        }
        "compose" => {
            let k = kappa(obj)?;
            let p1 = pose(obj, "p1", k)?;
            let p2 = pose(obj, "p2", k)?;
            Ok(json!({ "pose": pose_json(p1.compose(k, p2))? }))
        }
        "inverse" => {
            let k = kappa(obj)?;
            let p = pose(obj, "p", k)?;
            Ok(json!({ "pose": pose_json(p.inverse())? }))
        }
        "apply" => {
            let k = kappa(obj)?;
            let p = pose(obj, "p", k)?;
            let z = point(obj, "z", k)?;
            Ok(json!({ "z": complex_json(p.apply(k, z))? }))
        }
        "exp" => {
            let k = kappa(obj)?;
            let omega = number(obj, "omega")?;
            let v = complex(obj, "v")?;
            let t = number(obj, "t")?;
            let g = Twist::new(omega, v).exp(k, t);
            Ok(json!({ "alpha": complex_json(g.alpha)?, "beta": complex_json(g.beta)? }))
        }
        "log" => {
            let k = kappa(obj)?;
            let g = Isometry::new(complex(obj, "alpha")?, complex(obj, "beta")?);
            let det = g.det(k);
            if !(det > 0.0) || !det.is_finite() {
                return Err("(alpha, beta) is not an isometry: |α|² + κ|β|² ≤ 0".into());
            }
            let xi = log(k, g.renormalized(k));
            Ok(json!({ "omega": finite(xi.omega)?, "v": complex_json(xi.v)? }))
        }
        "midpoint" => {
            let k = kappa(obj)?;
            let z1 = point(obj, "z1", k)?;
            let z2 = point(obj, "z2", k)?;
            Ok(json!({ "m": complex_json(midpoint(k, z1, z2))? }))
        }
        "circle" => {
            let k = kappa(obj)?;
            let o = point(obj, "center", k)?;
            let r = number(obj, "radius")?;
            if r < 0.0 {
                return Err("radius must be ≥ 0".into());
            }
            let circle = geodesic_circle(k, o, r).ok_or("the circle degenerates to a line")?;
            Ok(json!({
                "c": complex_json(circle.centre)?,
                "r": finite(circle.radius)?,
                "exterior": circle.exterior,
            }))
        }
        "reduce_point" => {
            let s = surface(obj)?.surface();
            let z = point(obj, "z", s.kappa)?;
            let r = s.try_reduce_point(z).map_err(|e| e.to_string())?;
            Ok(json!({ "z": complex_json(r.value)?, "parity": r.deck.parity.bit() }))
        }
        "reduce_pose" => {
            let s = surface(obj)?.surface();
            let p = pose(obj, "p", s.kappa)?;
            let r = s.try_reduce_pose(p).map_err(|e| e.to_string())?;
            Ok(json!({ "pose": pose_json(r.value)? }))
        }
        "surface_distance" => {
            let s = surface(obj)?.surface();
            let z1 = point(obj, "z1", s.kappa)?;
            let z2 = point(obj, "z2", s.kappa)?;
            let d = s.try_distance(z1, z2).map_err(|e| e.to_string())?;
            Ok(json!({ "d": finite(d)? }))
        }
        other => Err(format!("unknown op {other:?}")),
    }
}

fn number(obj: &Map<String, Value>, key: &str) -> Res<f64> {
    let v = obj
        .get(key)
        .ok_or_else(|| format!("missing field {key:?}"))?;
    let x = v
        .as_f64()
        .ok_or_else(|| format!("field {key:?} is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("field {key:?} is not finite"))
    }
}

fn kappa(obj: &Map<String, Value>) -> Res<Kappa> {
    Kappa::try_new(number(obj, "kappa")?).ok_or_else(|| "kappa is not finite".into())
}

fn complex_value(v: &Value, key: &str) -> Res<Complex> {
    let arr = v
        .as_array()
        .filter(|a| a.len() == 2)
        .ok_or_else(|| format!("field {key:?} is not an [x, y] pair"))?;
    let x = arr[0].as_f64();
    let y = arr[1].as_f64();
    match (x, y) {
        (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Ok(c(x, y)),
        _ => Err(format!("field {key:?} must hold two finite numbers")),
    }
}

fn complex(obj: &Map<String, Value>, key: &str) -> Res<Complex> {
    complex_value(
        obj.get(key)
            .ok_or_else(|| format!("missing field {key:?}"))?,
        key,
    )
}

fn point(obj: &Map<String, Value>, key: &str, k: Kappa) -> Res<Complex> {
    let z = complex(obj, key)?;
    if k.in_chart(z) {
        Ok(z)
    } else {
        Err(format!("field {key:?} is outside the chart"))
    }
}

fn pose(obj: &Map<String, Value>, key: &str, k: Kappa) -> Res<Isometry> {
    let p = obj
        .get(key)
        .and_then(Value::as_object)
        .ok_or_else(|| format!("field {key:?} is not a pose object"))?;
    let a = point(p, "a", k).map_err(|e| format!("{key}: {e}"))?;
    let theta = number(p, "theta").map_err(|e| format!("{key}: {e}"))?;
    let parity = p
        .get("parity")
        .and_then(Value::as_u64)
        .and_then(|b| u8::try_from(b).ok())
        .and_then(Parity::from_bit)
        .ok_or_else(|| format!("{key}: field \"parity\" must be 0 or 1"))?;
    Ok(Isometry::from_pose(k, a, theta, parity))
}

fn surface(obj: &Map<String, Value>) -> Res<SurfaceKind> {
    obj.get("surface")
        .and_then(Value::as_str)
        .ok_or("missing string field \"surface\"")?
        .parse()
        .map_err(|e: crate::surface::UnknownSurface| e.to_string())
}

fn finite(x: f64) -> Res<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err("result is not finite".into())
    }
}

fn complex_json(z: Complex) -> Res<Value> {
    Ok(json!([finite(z.re)?, finite(z.im)?]))
}

fn pose_json(p: Isometry) -> Res<Value> {
    let (a, theta, parity) = p.to_pose();
    if !a.is_finite() {
        return Err("the pose's position is the point at infinity".into());
    }
    Ok(json!({ "a": complex_json(a)?, "theta": finite(theta)?, "parity": parity.bit() }))
}

/// The vector file's tolerance: `|got − want| ≤ TOLERANCE·max(1, |want|)`.
pub const TOLERANCE: f64 = 1e-12;

/// Compare an answer with the expected one under the contract's rules (numbers and complex
/// numbers to [`TOLERANCE`] relative, `theta` modulo 2π, everything else exactly; an expected
/// error only needs an error). `Err` says where they differ.
///
/// # Errors
/// A description of the first difference.
pub fn compare(got: &Value, want: &Value) -> Result<(), String> {
    compare_at(got, want, "")
}

fn compare_at(got: &Value, want: &Value, path: &str) -> Result<(), String> {
    if let Some(w) = want.as_object() {
        let g = got
            .as_object()
            .ok_or_else(|| format!("{path}: expected an object, got {got}"))?;
        if w.contains_key("error") {
            return if g.contains_key("error") {
                Ok(())
            } else {
                Err(format!("{path}: expected an error, got {got}"))
            };
        }
        if let Some(e) = g.get("error") {
            return Err(format!("{path}: unexpected error {e}"));
        }
        if g.len() != w.len() {
            return Err(format!("{path}: keys differ: got {got}, want {want}"));
        }
        for (key, wv) in w {
            let gv = g
                .get(key)
                .ok_or_else(|| format!("{path}: missing key {key:?}"))?;
            let sub = format!("{path}.{key}");
            if key == "theta" {
                let (Some(a), Some(b)) = (gv.as_f64(), wv.as_f64()) else {
                    return Err(format!("{sub}: not a number"));
                };
                let d = crate::isometry::wrap_angle(a - b).abs();
                if d > TOLERANCE * b.abs().max(1.0) {
                    return Err(format!("{sub}: got {a}, want {b} (diff {d:e} mod 2π)"));
                }
            } else {
                compare_at(gv, wv, &sub)?;
            }
        }
        return Ok(());
    }
    if let Some(w) = want.as_array() {
        let g = got
            .as_array()
            .ok_or_else(|| format!("{path}: expected an array, got {got}"))?;
        let nums = |a: &Vec<Value>| -> Option<Vec<f64>> { a.iter().map(Value::as_f64).collect() };
        if let (Some(gn), Some(wn)) = (nums(g), nums(w))
            && gn.len() == 2
            && wn.len() == 2
        {
            let d = ((gn[0] - wn[0]).powi(2) + (gn[1] - wn[1]).powi(2)).sqrt();
            let m = (wn[0] * wn[0] + wn[1] * wn[1]).sqrt();
            if !(d <= TOLERANCE * m.max(1.0)) {
                return Err(format!("{path}: got {got}, want {want} (diff {d:e})"));
            }
            return Ok(());
        }
        if g.len() != w.len() {
            return Err(format!("{path}: lengths differ: got {got}, want {want}"));
        }
        for (i, (gv, wv)) in g.iter().zip(w).enumerate() {
            compare_at(gv, wv, &format!("{path}[{i}]"))?;
        }
        return Ok(());
    }
    if let (Some(wn), false) = (want.as_f64(), want.is_u64() && path.ends_with("parity")) {
        let gn = got
            .as_f64()
            .ok_or_else(|| format!("{path}: expected a number, got {got}"))?;
        let d = (gn - wn).abs();
        if !(d <= TOLERANCE * wn.abs().max(1.0)) {
            return Err(format!("{path}: got {gn}, want {wn} (diff {d:e})"));
        }
        return Ok(());
    }
    if got == want {
        Ok(())
    } else {
        Err(format!("{path}: got {got}, want {want}"))
    }
}
