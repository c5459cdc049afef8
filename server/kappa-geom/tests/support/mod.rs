//! Shared test helpers: float comparison with an explicit tolerance and a readable failure.
#![allow(dead_code, unreachable_pub)]

use kappa_geom::Complex;

/// `|a − b| ≤ tol·max(1, |b|)`, printing both values, the tolerance and the difference.
#[track_caller]
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    let d = (a - b).abs();
    assert!(
        d <= tol * b.abs().max(1.0),
        "{what}: got {a:e}, want {b:e}, diff {d:e} > tol {tol:e}"
    );
}

/// Relative comparison: `|a − b| ≤ tol·|b|`.
#[track_caller]
pub fn close_rel(a: f64, b: f64, tol: f64, what: &str) {
    let d = (a - b).abs();
    assert!(
        d <= tol * b.abs(),
        "{what}: got {a:e}, want {b:e}, rel diff {:e} > tol {tol:e}",
        d / b.abs()
    );
}

/// Complex comparison: `|a − b| ≤ tol·max(1, |b|)`.
#[track_caller]
pub fn close_c(a: Complex, b: Complex, tol: f64, what: &str) {
    let d = (a - b).abs();
    assert!(
        d <= tol * b.abs().max(1.0),
        "{what}: got {a:?}, want {b:?}, diff {d:e} > tol {tol:e}"
    );
}
