//! # kappa-geom: the κ-generic geometry kernel
//!
//! One set of concrete types for hyperbolic (κ < 0), Euclidean (κ = 0) and elliptic (κ > 0)
//! geometry, with κ a value — no trait or module per geometry. The math, verified, is
//! `shared/GEOMETRY.md`; section numbers (§n) below refer to it.
//!
//! ## Conventions
//! - **Chart.** Points are complex numbers z with metric `ds = 2|dz|/(1+κ|z|²)` of Gauss
//!   curvature κ. κ < 0: the disk `|z| < 1/√−κ` (Poincaré); κ > 0: the plane plus ∞
//!   (stereographic), ∞ the antipode of 0.
//! - **Isometries** are `(α, β, ε)` acting by `z ↦ (αw + β)/(−κβ̄w + ᾱ)` with `w = z` (ε even) or
//!   `w = z̄` (ε odd, orientation reversing), normalised to `|α|² + κ|β|² = 1`; ±(α, β) is the same
//!   map. Products compose right to left: `(g·h)(z) = g(h(z))`.
//! - **Poses** are isometries: `P(0)` is the body's position, `2 arg α` its heading, ε whether it
//!   is mirrored. Body motion multiplies on the right (`P·exp(hξ)`), deck maps on the left (`g·P`).
//! - **Model space.** The embedding `X(z) = (1−κ|z|², 2x, 2y)/(1+κ|z|²)` and the normals `n` of
//!   sides and geodesics (`n·X = sin_κ` of the signed distance) are glam's [`DVec3`]; complex
//!   numbers and Möbius maps use the own [`Complex`] (glam has no complex division).
//! - **Determinism.** Transcendentals come from the pure-Rust `libm` crate (glam's too, by its
//!   `libm` feature); every formula has a fixed operation order (glam's `dot` sums `x, y, z` left
//!   to right) and Rust never contracts to FMA, so the same inputs give the same bits on every
//!   platform.
//!
//! ## Layout
//! - [`complex`]: the complex number type.
//! - [`kappa`]: [`Kappa`], κ-trigonometry, distance, the model embedding and Klein coordinate (§1–2, §4).
//! - [`isometry`]: [`Isometry`] (= pose), products, inverse, action, push-forwards (§3).
//! - [`lie`]: [`Twist`] (body velocity), `exp`, `log` (§5).
//! - [`construct`]: midpoints, half-turns, reflections, bisectors, circles, lines (§4).
//! - [`surface`]: the three closed surfaces as data: reduction, ghosts, distance, interpolation (§7).
//! - `conformance` (feature `json`, on by default): the JSON-lines query interface shared with
//!   the TypeScript kernel.
//! - [`generated`]: files generated from the surface data (TypeScript constants).

pub mod complex;
#[cfg(feature = "json")]
pub mod conformance;
pub mod construct;
pub mod generated;
pub mod isometry;
pub mod kappa;
pub mod lie;
pub mod surface;

pub use complex::{Complex, c};
/// glam's `f64` 3-vector: the model points `X(z)` and the side and geodesic normals.
pub use glam::DVec3;
pub use isometry::{Isometry, Parity, distance_to_image, wrap_angle};
pub use kappa::Kappa;
pub use lie::{Twist, log};
pub use surface::{ReduceError, Reduced, Surface, SurfaceKind};
