//! Generates the cross-language geometry vectors (`shared-proto/vectors/geometry.json`): queries
//! of the conformance contract with the Rust kernel's answers, replayed by both test suites.
//!
//! Run with (from the repository root)
//! ```text
//! cargo run --release -q -p kappa-geom --bin kappa-geom-vectors -- shared-proto/vectors/geometry.json
//! cargo run --release -q -p kappa-geom --bin kappa-geom-vectors -- --check shared-proto/vectors/geometry.json
//! ```
//! The queries come from a fixed seed, so the file only changes when the kernel's answers do.

use std::process::ExitCode;

use kappa_geom::conformance::answer;
use kappa_geom::{Complex, Isometry, Kappa, Surface, SurfaceKind, c};
use serde_json::{Value, json};

const COMMAND: &str = "cargo run --release -q -p kappa-geom --bin kappa-geom-vectors -- shared-proto/vectors/geometry.json";
/// Cases whose reduction passes within this of a decision (a side test against the tolerance, or
/// two sides' tests against each other) are left out: there a last-bit difference between two
/// correct kernels may pick another deck element.
const MARGIN: f64 = 1e-9;
const KAPPAS: [f64; 7] = [-1.0, 0.0, 1.0, 0.37, -2.5, 1e-9, -1e-9];

/// SplitMix64: a tiny fixed generator, enough for reproducible test inputs.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    /// A chart point at metric distance up to `max_d` from 0 (κ < 0 needs it finite).
    fn point(&mut self, k: Kappa, max_d: f64) -> Complex {
        let d = self.range(0.0, max_d);
        let phi = self.range(-3.2, 3.2);
        let r = if k.value() < 0.0 {
            k.chart_radius(d)
        } else {
            // κ ≥ 0: chart radius up to about 3 (beyond the RP² rim too).
            self.range(0.0, 3.0)
        };
        Complex::from_polar(r, phi)
    }
    fn pose(&mut self, k: Kappa, max_d: f64) -> Value {
        let a = self.point(k, max_d);
        json!({"a": [a.re, a.im], "theta": self.range(-7.0, 7.0), "parity": self.next_u64() & 1})
    }
}

fn z(v: Complex) -> Value {
    json!([v.re, v.im])
}

/// The smallest distance to a decision along the reduction of a position (see [`MARGIN`]).
fn reduction_margin(s: &Surface, mut p: Isometry) -> f64 {
    let k = s.kappa;
    let mut margin = f64::INFINITY;
    for _ in 0..kappa_geom::surface::MAX_REDUCE_STEPS {
        let x = p.embed_position(k);
        let mut tests: Vec<f64> = s.sides.iter().map(|side| side.normal.dot(x)).collect();
        let (j, t) = tests
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (i, t)| if t > b.1 { (i, t) } else { b },
            );
        margin = margin.min((t - kappa_geom::surface::REDUCE_TOLERANCE).abs());
        if t <= kappa_geom::surface::REDUCE_TOLERANCE {
            return margin;
        }
        tests.remove(j);
        if let Some(second) = tests.iter().copied().reduce(f64::max) {
            margin = margin.min(t - second);
        }
        p = s.sides[j].pairing_inv.compose(k, p);
    }
    0.0
}

fn cases() -> Vec<Value> {
    let mut rng = Rng(0x6b61_7070_6121);
    let mut qs: Vec<Value> = Vec::new();

    // The golden values of GEOMETRY.md §9.
    for k in [-1.0, 0.0, 1.0] {
        qs.push(json!({"op":"distance","kappa":k,"z1":[0.3,0.2],"z2":[-0.1,0.5]}));
        qs.push(json!({"op":"compose","kappa":k,
            "p1":{"a":[0.2,0.1],"theta":0.5,"parity":0},"p2":{"a":[-0.3,0.4],"theta":-1.2,"parity":0}}));
        qs.push(json!({"op":"exp","kappa":k,"omega":0.7,"v":[1.3,0.2],"t":2.0}));
        qs.push(json!({"op":"midpoint","kappa":k,"z1":[0.0,0.0],"z2":[0.5,0.5]}));
        qs.push(json!({"op":"circle","kappa":k,"center":[0.4,0.1],"radius":0.5}));
    }
    qs.push(json!({"op":"reduce_point","surface":"genus2","z":[0.9,0.3]}));
    qs.push(json!({"op":"reduce_pose","surface":"elliptic","p":{"a":[1.02,0.0],"theta":0.0,"parity":0}}));

    // Random queries for several κ.
    for &kv in &KAPPAS {
        let k = Kappa::new(kv);
        let max_d = 3.0;
        for _ in 0..12 {
            let (a, b) = (rng.point(k, max_d), rng.point(k, max_d));
            qs.push(json!({"op":"distance","kappa":kv,"z1":z(a),"z2":z(b)}));
            qs.push(json!({"op":"midpoint","kappa":kv,"z1":z(a),"z2":z(b)}));
            qs.push(
                json!({"op":"compose","kappa":kv,"p1":rng.pose(k, max_d),"p2":rng.pose(k, max_d)}),
            );
            qs.push(json!({"op":"inverse","kappa":kv,"p":rng.pose(k, max_d)}));
            let p = rng.pose(k, max_d);
            qs.push(json!({"op":"apply","kappa":kv,"p":p,"z":z(a)}));
            let v = c(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            let omega = rng.range(-3.0, 3.0);
            let t = rng.range(-2.0, 2.0);
            qs.push(json!({"op":"exp","kappa":kv,"omega":omega,"v":z(v),"t":t}));
            // log of a random element (from a random pose) and of a small one.
            let g = Isometry::from_pose(
                k,
                rng.point(k, 1.5),
                rng.range(-3.0, 3.0),
                kappa_geom::Parity::Even,
            );
            qs.push(json!({"op":"log","kappa":kv,"alpha":z(g.alpha),"beta":z(g.beta)}));
            let small = kappa_geom::Twist::new(1e-7 * omega, v.scale(1e-7)).exp(k, 1.0);
            qs.push(json!({"op":"log","kappa":kv,"alpha":z(small.alpha),"beta":z(small.beta)}));
            qs.push(json!({"op":"circle","kappa":kv,"center":z(a),"radius":rng.range(0.0, 2.5)}));
        }
    }
    // κ > 0 circles whose disk contains ∞ (exterior of the chart circle).
    qs.push(json!({"op":"circle","kappa":1.0,"center":[0.8,0.5],"radius":2.5}));
    qs.push(json!({"op":"circle","kappa":0.37,"center":[2.0,-1.0],"radius":4.0}));

    // Surfaces: points and poses near and far, with reduction margins checked.
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        let name = kind.as_str();
        let mut kept = 0;
        while kept < 40 {
            let max_d = if kept < 30 { s.circumradius * 1.6 } else { 9.0 };
            let a = rng.point(k, max_d);
            let b = rng.point(k, max_d);
            let theta = rng.range(-3.2, 3.2);
            let parity =
                kappa_geom::Parity::from_bit((rng.next_u64() & 1) as u8).unwrap_or_default();
            let pa = Isometry::from_pose(k, a, theta, parity);
            let pb = Isometry::from_pose(k, b, 0.0, kappa_geom::Parity::Even);
            if reduction_margin(s, pa) < MARGIN || reduction_margin(s, pb) < MARGIN {
                continue;
            }
            kept += 1;
            qs.push(json!({"op":"reduce_point","surface":name,"z":z(a)}));
            qs.push(json!({"op":"reduce_pose","surface":name,
                "p":{"a":z(a),"theta":theta,"parity":parity.bit()}}));
            qs.push(json!({"op":"surface_distance","surface":name,"z1":z(a),"z2":z(b)}));
        }
    }

    // Malformed queries: each must be an error, and the process must go on.
    qs.push(json!({"op":"nope","kappa":1}));
    qs.push(json!({"kappa":1,"z1":[0,0],"z2":[1,1]}));
    qs.push(json!({"op":"distance","kappa":-1,"z1":[0.5,0.0]}));
    qs.push(json!({"op":"distance","kappa":-1,"z1":[1.5,0.0],"z2":[0,0]}));
    qs.push(json!({"op":"distance","kappa":"x","z1":[0,0],"z2":[0,0]}));
    qs.push(json!({"op":"distance","kappa":0,"z1":[0],"z2":[0,0]}));
    qs.push(json!({"op":"circle","kappa":0,"center":[0,0],"radius":-1}));
    qs.push(json!({"op":"reduce_point","surface":"klein-bottle","z":[0,0]}));
    qs.push(json!({"op":"reduce_point","surface":"torus","z":[1e9,0]}));
    qs.push(json!({"op":"compose","kappa":0,"p1":{"a":[0,0],"theta":0,"parity":2},"p2":{"a":[0,0],"theta":0,"parity":0}}));
    qs.push(json!({"op":"log","kappa":-1,"alpha":[0.1,0],"beta":[1,0]}));
    qs.push(json!([1, 2, 3]));

    let mut out: Vec<Value> = qs
        .into_iter()
        .map(|q| {
            let a = answer(&q);
            json!({"query": q, "answer": a})
        })
        .collect();
    // Lines that are not JSON at all, sent as they are.
    for raw in [
        "{not json",
        "",
        "{\"op\":\"distance\",\"kappa\":1e999,\"z1\":[0,0],\"z2\":[0,0]}",
    ] {
        if raw.is_empty() {
            continue;
        }
        let a = kappa_geom::conformance::answer_line(raw);
        out.push(json!({"raw": raw, "answer": a}));
    }
    out
}

fn render(cases: &[Value]) -> String {
    let mut s = String::new();
    s.push_str("{\n");
    s.push_str(&format!("  \"generated_by\": {},\n", json!(COMMAND)));
    s.push_str(&format!(
        "  \"tolerance\": {:e},\n",
        kappa_geom::conformance::TOLERANCE
    ));
    s.push_str("  \"cases\": [\n");
    for (i, case) in cases.iter().enumerate() {
        let sep = if i + 1 == cases.len() { "" } else { "," };
        s.push_str(&format!("    {case}{sep}\n"));
    }
    s.push_str("  ]\n}\n");
    s
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let check = args.iter().any(|a| a == "--check");
    let Some(path) = args.iter().find(|a| !a.starts_with("--")) else {
        eprintln!("usage: kappa-geom-vectors [--check] FILE");
        return ExitCode::from(2);
    };
    let content = render(&cases());
    match kappa_geom::generated::write_or_check(std::path::Path::new(path), &content, check) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("kappa-geom-vectors: {e}");
            ExitCode::FAILURE
        }
    }
}
