//! Body velocities (the Lie algebra), `exp` and `log` (GEOMETRY.md §5).

use crate::complex::{Complex, c};
use crate::isometry::Isometry;
use crate::kappa::Kappa;

/// Below this `|x|` the functions `C(x) = cos√x`, `Ŝ(x) = sin√x/√x` use their series (§5).
pub const EXP_SERIES_THRESHOLD: f64 = 1e-6;
/// Below this `|σ²|` `log` uses `s = 1 − σ²/6` (§5).
pub const LOG_SERIES_THRESHOLD: f64 = 1e-12;

/// A body velocity `ξ = (ω, v)`: `v` the complex body velocity (Re v forward, Im v to the left,
/// metric units per second), `ω` the turn rate relative to parallel transport (rad/s).
/// Motion at constant ξ is `P(t) = P₀·exp(tξ)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// ω, rad/s.
    pub omega: f64,
    /// v, metric units per second, in the body frame.
    pub v: Complex,
}

impl Twist {
    /// `(ω, v)`.
    #[inline]
    #[must_use]
    pub const fn new(omega: f64, v: Complex) -> Self {
        Self { omega, v }
    }

    /// `exp(tξ) = (c + i S ω/2, S v/2)` with `Δ = (ω² + κ|v|²)/4`, `x = Δt²`, `c = C(x)`,
    /// `S = t·Ŝ(x)`. Exactly as in §5: the sign of (α, β) is not normalised.
    #[must_use]
    pub fn exp(self, k: Kappa, t: f64) -> Isometry {
        let delta = 0.25 * (self.omega * self.omega + k.value() * self.v.norm_sqr());
        let x = delta * t * t;
        let (cc, shat) = cos_sinc_sqrt(x);
        let s = t * shat;
        Isometry::new(c(cc, 0.5 * s * self.omega), self.v.scale(0.5 * s))
    }

    /// The speed `|v|`.
    #[inline]
    #[must_use]
    pub fn speed(self) -> f64 {
        self.v.abs()
    }
}

/// `(C(x), Ŝ(x)) = (cos√x, sin√x/√x)` for x > 0, `(cosh√−x, sinh√−x/√−x)` for x < 0, by series near 0.
#[inline]
#[must_use]
pub fn cos_sinc_sqrt(x: f64) -> (f64, f64) {
    if x.abs() < EXP_SERIES_THRESHOLD {
        (
            1.0 - x * (0.5 - x * (1.0 / 24.0)),
            1.0 - x * (1.0 / 6.0 - x * (1.0 / 120.0)),
        )
    } else if x > 0.0 {
        let r = x.sqrt();
        (libm::cos(r), libm::sin(r) / r)
    } else {
        let r = (-x).sqrt();
        (libm::cosh(r), libm::sinh(r) / r)
    }
}

/// `log(α, β)`: the twist ξ with `exp(ξ) = ±(α, β)` (§5). Only the orientation-preserving part is
/// used; the element should be normalised.
#[must_use]
pub fn log(k: Kappa, g: Isometry) -> Twist {
    let (alpha, beta) = if g.alpha.re < 0.0 {
        (-g.alpha, -g.beta)
    } else {
        (g.alpha, g.beta)
    };
    let sigma2 = alpha.im * alpha.im + k.value() * beta.norm_sqr();
    let s = if sigma2.abs() <= LOG_SERIES_THRESHOLD {
        1.0 - sigma2 / 6.0
    } else if sigma2 > 0.0 {
        let r = sigma2.sqrt();
        r / libm::atan2(r, alpha.re)
    } else {
        let r = (-sigma2).sqrt();
        r / libm::asinh(r)
    };
    Twist::new(2.0 * alpha.im / s, beta.scale(2.0 / s))
}
