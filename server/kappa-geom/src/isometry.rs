//! Isometries with parity and the poses of bodies (GEOMETRY.md §3).

use glam::DVec3;

use crate::complex::{Complex, c};
use crate::kappa::Kappa;

/// Whether an isometry preserves (`Even`) or reverses (`Odd`) orientation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Parity {
    /// Orientation preserving: `z ↦ G(z)`.
    #[default]
    Even,
    /// Orientation reversing: `z ↦ G(z̄)`. A pose with odd parity is a mirrored body.
    Odd,
}

impl Parity {
    /// `ε₁ ⊕ ε₂`.
    #[inline]
    #[must_use]
    pub const fn xor(self, other: Self) -> Self {
        if self.is_odd() == other.is_odd() {
            Self::Even
        } else {
            Self::Odd
        }
    }

    /// Whether this is [`Parity::Odd`].
    #[inline]
    #[must_use]
    pub const fn is_odd(self) -> bool {
        matches!(self, Self::Odd)
    }

    /// 0 or 1.
    #[inline]
    #[must_use]
    pub const fn bit(self) -> u8 {
        self.is_odd() as u8
    }

    /// From 0 or 1; `None` for any other value.
    #[inline]
    #[must_use]
    pub const fn from_bit(b: u8) -> Option<Self> {
        match b {
            0 => Some(Self::Even),
            1 => Some(Self::Odd),
            _ => None,
        }
    }

    #[inline]
    fn apply_conj(self, z: Complex) -> Complex {
        if self.is_odd() { z.conj() } else { z }
    }
}

/// An isometry `I = (α, β, ε)` of the κ-plane: `z ↦ G(z)` or `z ↦ G(z̄)` with
/// `G(z) = (αz + β)/(−κβ̄z + ᾱ)`, normalised so that `|α|² + κ|β|² = 1`. (α, β) and (−α, −β) are the
/// same map. As a pose it places a body: `I(0)` is its position, `2 arg α` its heading.
///
/// κ is not stored: every operation takes it, so one value type serves every geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Isometry {
    /// α.
    pub alpha: Complex,
    /// β.
    pub beta: Complex,
    /// ε.
    pub parity: Parity,
}

impl Default for Isometry {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Isometry {
    /// The identity.
    pub const IDENTITY: Self = Self {
        alpha: Complex::ONE,
        beta: Complex::ZERO,
        parity: Parity::Even,
    };

    /// An orientation-preserving element `(α, β)` (not renormalised).
    #[inline]
    #[must_use]
    pub const fn new(alpha: Complex, beta: Complex) -> Self {
        Self {
            alpha,
            beta,
            parity: Parity::Even,
        }
    }

    /// `(α, β, ε)` (not renormalised).
    #[inline]
    #[must_use]
    pub const fn with_parity(alpha: Complex, beta: Complex, parity: Parity) -> Self {
        Self {
            alpha,
            beta,
            parity,
        }
    }

    /// The mirror in the line through 0 at angle φ: `z ↦ e^{2iφ} z̄`, i.e. `(e^{iφ}, 0, odd)`.
    #[must_use]
    pub fn mirror(phi: f64) -> Self {
        Self::with_parity(Complex::cis(phi), Complex::ZERO, Parity::Odd)
    }

    /// The rotation `R_θ = (e^{iθ/2}, 0)` about the chart origin.
    #[must_use]
    pub fn rotation(theta: f64) -> Self {
        Self::new(Complex::cis(0.5 * theta), Complex::ZERO)
    }

    /// The pose `M_{a,θ}(z) = (e^{iθ}z + a)/(1 − κāe^{iθ}z)` (§3), with parity ε (odd: applied
    /// to z̄, a mirrored body). `M(0) = a`, heading θ.
    #[must_use]
    pub fn from_pose(k: Kappa, a: Complex, theta: f64, parity: Parity) -> Self {
        let n = 1.0 / k.w(a).sqrt();
        let h = Complex::cis(0.5 * theta);
        Self::with_parity(h.scale(n), (a * h.conj()).scale(n), parity)
    }

    /// Chart translation taking 0 to `a` along the geodesic: `M_{a,0} = T_a⁻¹`.
    #[must_use]
    pub fn translation_to(k: Kappa, a: Complex) -> Self {
        let n = 1.0 / k.w(a).sqrt();
        Self::new(c(n, 0.0), a.scale(n))
    }

    /// Forward translation by metric distance `s` along the body x-axis: `(cos_κ(s/2), sin_κ(s/2))`.
    #[must_use]
    pub fn forward(k: Kappa, s: f64) -> Self {
        Self::new(c(k.cos(0.5 * s), 0.0), c(k.sin(0.5 * s), 0.0))
    }

    /// Position `I(0) = β/ᾱ` (κ > 0 with α = 0: the point at infinity; the result is not finite).
    #[inline]
    #[must_use]
    pub fn position(self) -> Complex {
        self.beta / self.alpha.conj()
    }

    /// Heading `θ = 2 arg α` in (−π, π] (wrapped).
    #[inline]
    #[must_use]
    pub fn heading(self) -> f64 {
        wrap_angle(2.0 * self.alpha.arg())
    }

    /// `(a, θ, ε)`.
    #[inline]
    #[must_use]
    pub fn to_pose(self) -> (Complex, f64, Parity) {
        (self.position(), self.heading(), self.parity)
    }

    /// `|α|² + κ|β|²` (1 for a normalised element).
    #[inline]
    #[must_use]
    pub fn det(self, k: Kappa) -> f64 {
        self.alpha.norm_sqr() + k.value() * self.beta.norm_sqr()
    }

    /// Divide by `√(|α|² + κ|β|²)`; done after every product and after dequantising.
    #[inline]
    #[must_use]
    pub fn renormalized(self, k: Kappa) -> Self {
        let s = 1.0 / self.det(k).sqrt();
        Self::with_parity(self.alpha.scale(s), self.beta.scale(s), self.parity)
    }

    /// `(α, β) ↦ (ᾱ, β̄)`, keeping ε: the matrix conjugated by `z ↦ z̄`.
    #[inline]
    #[must_use]
    pub const fn conj_matrix(self) -> Self {
        Self::with_parity(self.alpha.conj(), self.beta.conj(), self.parity)
    }

    /// The product `self·other` (other applied first):
    /// `(A₁,ε₁)(A₂,ε₂) = (A₁·conj^{ε₁}(A₂), ε₁⊕ε₂)`, with
    /// `(α₁,β₁)(α₂,β₂) = (α₁α₂ − κβ₁β̄₂, α₁β₂ + β₁ᾱ₂)`. Not renormalised: see [`Isometry::compose`].
    #[inline]
    #[must_use]
    pub fn mul_raw(self, k: Kappa, other: Self) -> Self {
        let a2 = self.parity.apply_conj(other.alpha);
        let b2 = self.parity.apply_conj(other.beta);
        Self::with_parity(
            self.alpha * a2 - (self.beta * b2.conj()).scale(k.value()),
            self.alpha * b2 + self.beta * a2.conj(),
            self.parity.xor(other.parity),
        )
    }

    /// The renormalised product `self·other` (other applied first).
    #[inline]
    #[must_use]
    pub fn compose(self, k: Kappa, other: Self) -> Self {
        self.mul_raw(k, other).renormalized(k)
    }

    /// The inverse `(conj^ε(ᾱ, −β), ε)`.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        let a = self.alpha.conj();
        let b = -self.beta;
        Self::with_parity(
            self.parity.apply_conj(a),
            self.parity.apply_conj(b),
            self.parity,
        )
    }

    /// The numerator and denominator of `G(w)`, `w = z` or `z̄` by parity: `I(z) = N/D`.
    /// Kept apart so that callers can handle `D = 0` (the point at infinity for κ > 0).
    #[inline]
    #[must_use]
    pub fn apply_homogeneous(self, k: Kappa, z: Complex) -> (Complex, Complex) {
        let w = self.parity.apply_conj(z);
        (
            self.alpha * w + self.beta,
            self.alpha.conj() - (self.beta.conj() * w).scale(k.value()),
        )
    }

    /// `I(z)`.
    #[inline]
    #[must_use]
    pub fn apply(self, k: Kappa, z: Complex) -> Complex {
        let (n, d) = self.apply_homogeneous(k, z);
        n / d
    }

    /// `G'(w) = 1/(−κβ̄w + ᾱ)²` of the holomorphic part G, at `w`.
    #[inline]
    #[must_use]
    pub fn holomorphic_derivative(self, k: Kappa, w: Complex) -> Complex {
        let d = self.alpha.conj() - (self.beta.conj() * w).scale(k.value());
        (d * d).recip()
    }

    /// Push a chart velocity `v` at `q` forward by this isometry (§3):
    /// even `v ↦ G'(q) v`, odd `v ↦ G'(q̄) v̄`.
    #[must_use]
    pub fn push_velocity(self, k: Kappa, q: Complex, v: Complex) -> Complex {
        let w = self.parity.apply_conj(q);
        self.holomorphic_derivative(k, w) * self.parity.apply_conj(v)
    }

    /// Push a chart momentum `p = 8q̇/w²` at `q` forward (§3):
    /// even `p ↦ p / conj(G'(q))`, odd `p ↦ p̄ / conj(G'(q̄))`. Energy `|p|²w²/16` is invariant.
    #[must_use]
    pub fn push_momentum(self, k: Kappa, q: Complex, p: Complex) -> Complex {
        let w = self.parity.apply_conj(q);
        self.parity.apply_conj(p) / self.holomorphic_derivative(k, w).conj()
    }

    /// The embedding `X` of this pose's position, computed without division as
    /// `(|α|² − κ|β|², 2αβ)` (valid for a normalised element, also where `I(0) = ∞`).
    #[inline]
    #[must_use]
    pub fn embed_position(self, k: Kappa) -> DVec3 {
        let ab = self.alpha * self.beta;
        DVec3::new(
            self.alpha.norm_sqr() - k.value() * self.beta.norm_sqr(),
            2.0 * ab.re,
            2.0 * ab.im,
        )
    }

    /// Whether α and β are finite.
    #[inline]
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.alpha.is_finite() && self.beta.is_finite()
    }
}

/// Wrap an angle into (−π, π].
#[must_use]
pub fn wrap_angle(t: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    if t > -PI && t <= PI {
        return t;
    }
    let r = t - TAU * libm::round(t / TAU);
    if r <= -PI {
        r + TAU
    } else if r > PI {
        r - TAU
    } else {
        r
    }
}

/// Distance from `z` to the image `I(w)`, computed homogeneously
/// (`|z·D − N| / |D̄ + κ N̄ z|` with `I(w) = N/D`), so that `I(w) = ∞` on a κ > 0 chart is fine.
#[must_use]
pub fn distance_to_image(k: Kappa, z: Complex, g: Isometry, w: Complex) -> f64 {
    let (n, d) = g.apply_homogeneous(k, w);
    let num = (z * d - n).abs();
    let den = (d.conj() + (n.conj() * z).scale(k.value())).abs();
    k.two_arctan_ratio(num, den)
}
