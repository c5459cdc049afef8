//! The curvature κ as a value, κ-trigonometry and distance (GEOMETRY.md §1–2).

use glam::DVec3;

use crate::complex::Complex;

/// Below this `|κx²|` the κ-trig functions use their power series: it keeps them smooth and free
/// of 0/0 as κ → 0 (the viewer's continuous κ morph), with truncation error far below 1 ulp.
pub const SERIES_THRESHOLD: f64 = 1e-3;

/// The Gauss curvature κ of the chart metric `ds = 2|dz|/(1+κ|z|²)`, with `√|κ|` precomputed.
///
/// Every rule of the game is written once against this value: κ < 0 hyperbolic, κ = 0 Euclidean,
/// κ > 0 elliptic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kappa {
    k: f64,
    sqrt_abs: f64,
}

impl Kappa {
    /// κ = −1.
    pub const HYPERBOLIC: Self = Self {
        k: -1.0,
        sqrt_abs: 1.0,
    };
    /// κ = 0.
    pub const FLAT: Self = Self {
        k: 0.0,
        sqrt_abs: 0.0,
    };
    /// κ = +1.
    pub const ELLIPTIC: Self = Self {
        k: 1.0,
        sqrt_abs: 1.0,
    };

    /// A curvature value. Returns `None` unless `k` is finite.
    #[must_use]
    pub fn try_new(k: f64) -> Option<Self> {
        k.is_finite().then(|| Self {
            k,
            sqrt_abs: k.abs().sqrt(),
        })
    }

    /// A curvature value.
    ///
    /// # Panics
    /// If `k` is not finite. See also [`Kappa::try_new`].
    #[must_use]
    pub fn new(k: f64) -> Self {
        Self::try_new(k).expect("κ must be finite")
    }

    /// κ.
    #[inline]
    #[must_use]
    pub const fn value(self) -> f64 {
        self.k
    }

    /// `√|κ|`.
    #[inline]
    #[must_use]
    pub const fn sqrt_abs(self) -> f64 {
        self.sqrt_abs
    }

    /// `w(z) = 1 + κ|z|²`.
    #[inline]
    #[must_use]
    pub fn w(self, z: Complex) -> f64 {
        1.0 + self.k * z.norm_sqr()
    }

    /// The conformal factor `λ(z) = 2/w(z)`: `ds = λ|dz|`.
    #[inline]
    #[must_use]
    pub fn lambda(self, z: Complex) -> f64 {
        2.0 / self.w(z)
    }

    /// Whether `z` is a finite point of the chart (κ < 0: inside the disk `|z| < 1/√−κ`).
    #[inline]
    #[must_use]
    pub fn in_chart(self, z: Complex) -> bool {
        z.is_finite() && (self.k >= 0.0 || self.w(z) > 0.0)
    }

    /// `tan_κ x`.
    #[must_use]
    pub fn tan(self, x: f64) -> f64 {
        let kx2 = self.k * x * x;
        if kx2.abs() < SERIES_THRESHOLD {
            // x(1 + u/3 + 2u²/15 + 17u³/315 + 62u⁴/2835), u = κx².
            x * (1.0
                + kx2
                    * (1.0 / 3.0
                        + kx2 * (2.0 / 15.0 + kx2 * (17.0 / 315.0 + kx2 * (62.0 / 2835.0)))))
        } else if self.k > 0.0 {
            libm::tan(self.sqrt_abs * x) / self.sqrt_abs
        } else {
            libm::tanh(self.sqrt_abs * x) / self.sqrt_abs
        }
    }

    /// `sin_κ x`.
    #[must_use]
    pub fn sin(self, x: f64) -> f64 {
        let kx2 = self.k * x * x;
        if kx2.abs() < SERIES_THRESHOLD {
            x * (1.0
                - kx2
                    * (1.0 / 6.0
                        - kx2 * (1.0 / 120.0 - kx2 * (1.0 / 5040.0 - kx2 * (1.0 / 362_880.0)))))
        } else if self.k > 0.0 {
            libm::sin(self.sqrt_abs * x) / self.sqrt_abs
        } else {
            libm::sinh(self.sqrt_abs * x) / self.sqrt_abs
        }
    }

    /// `cos_κ x`.
    #[must_use]
    pub fn cos(self, x: f64) -> f64 {
        if self.k > 0.0 {
            libm::cos(self.sqrt_abs * x)
        } else if self.k < 0.0 {
            libm::cosh(self.sqrt_abs * x)
        } else {
            1.0
        }
    }

    /// `arctan_κ y`, the inverse of [`Kappa::tan`] (κ < 0: defined for `|y| < 1/√−κ`).
    #[must_use]
    pub fn arctan(self, y: f64) -> f64 {
        let ky2 = self.k * y * y;
        if ky2.abs() < SERIES_THRESHOLD {
            // Σ (−κ)ⁿ y^{2n+1}/(2n+1), u = κy² (GEOMETRY.md §1, the corrected sign of eq 5).
            y * (1.0
                - ky2
                    * (1.0 / 3.0
                        - ky2
                            * (1.0 / 5.0
                                - ky2 * (1.0 / 7.0 - ky2 * (1.0 / 9.0 - ky2 * (1.0 / 11.0))))))
        } else if self.k > 0.0 {
            libm::atan(self.sqrt_abs * y) / self.sqrt_abs
        } else {
            libm::atanh(self.sqrt_abs * y) / self.sqrt_abs
        }
    }

    /// `arcsin_κ y`, the inverse of [`Kappa::sin`] (κ > 0: `|y| ≤ 1/√κ`).
    #[must_use]
    pub fn arcsin(self, y: f64) -> f64 {
        let ky2 = self.k * y * y;
        if ky2.abs() < SERIES_THRESHOLD {
            // y(1 + u/6 + 3u²/40 + 5u³/112 + 35u⁴/1152)
            y * (1.0
                + ky2
                    * (1.0 / 6.0
                        + ky2 * (3.0 / 40.0 + ky2 * (5.0 / 112.0 + ky2 * (35.0 / 1152.0)))))
        } else if self.k > 0.0 {
            libm::asin(self.sqrt_abs * y) / self.sqrt_abs
        } else {
            libm::asinh(self.sqrt_abs * y) / self.sqrt_abs
        }
    }

    /// `2 arctan_κ(num/den)` in its stable form, for `num, den ≥ 0` (§2): κ > 0 through `atan2`,
    /// valid up to the antipode; κ < 0 through `artanh`.
    #[inline]
    #[must_use]
    pub fn two_arctan_ratio(self, num: f64, den: f64) -> f64 {
        if self.k > 0.0 {
            2.0 / self.sqrt_abs * libm::atan2(self.sqrt_abs * num, den)
        } else {
            2.0 * self.arctan(num / den)
        }
    }

    /// Geodesic distance `d(z₁, z₂) = 2 arctan_κ(|z₁−z₂| / |1+κ z̄₂ z₁|)` (§2).
    #[must_use]
    pub fn distance(self, z1: Complex, z2: Complex) -> f64 {
        let num = (z1 - z2).abs();
        let den = (Complex::ONE + (z2.conj() * z1).scale(self.k)).abs();
        self.two_arctan_ratio(num, den)
    }

    /// Distance from the chart origin: `d(0, z) = 2 arctan_κ|z|`.
    #[inline]
    #[must_use]
    pub fn distance_from_origin(self, z: Complex) -> f64 {
        self.two_arctan_ratio(z.abs(), 1.0)
    }

    /// The chart radius of a point at metric distance `r` from 0: `tan_κ(r/2)`.
    #[inline]
    #[must_use]
    pub fn chart_radius(self, r: f64) -> f64 {
        self.tan(0.5 * r)
    }

    /// The model embedding `X(z) = (1−κ|z|², 2x, 2y)/(1+κ|z|²)`, with `X₀² + κ(X₁²+X₂²) = 1` (§4).
    #[inline]
    #[must_use]
    pub fn embed(self, z: Complex) -> DVec3 {
        let kr2 = self.k * z.norm_sqr();
        let inv = 1.0 / (1.0 + kr2);
        DVec3::new((1.0 - kr2) * inv, 2.0 * z.re * inv, 2.0 * z.im * inv)
    }

    /// The projective (Klein / gnomonic) coordinate `k = 2z/(1−κ|z|²)`: geodesics are straight.
    #[inline]
    #[must_use]
    pub fn to_klein(self, z: Complex) -> Complex {
        z.scale(2.0 / (1.0 - self.k * z.norm_sqr()))
    }

    /// The inverse of [`Kappa::to_klein`]: `z = k/(1+√(1+κ|k|²))`.
    #[inline]
    #[must_use]
    pub fn from_klein(self, k: Complex) -> Complex {
        k.scale(1.0 / (1.0 + (1.0 + self.k * k.norm_sqr()).sqrt()))
    }
}
