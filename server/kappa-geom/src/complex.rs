//! A minimal complex number with a fixed operation order.
//!
//! Why not `num-complex`: its `norm`/`arg`/`exp` go through `std`'s platform libm, and its
//! division picks an algorithm we do not control. Bit-reproducible replays need every operation
//! here to be a fixed sequence of IEEE 754 `+ − × ÷ √` (Rust never contracts to FMA by itself) or a
//! call into the pure-Rust `libm` crate.

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A complex number `re + i·im`; also a chart point `z`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Complex {
    /// Real part (chart x).
    pub re: f64,
    /// Imaginary part (chart y).
    pub im: f64,
}

/// Shorthand constructor: `c(0.3, 0.2)` is `0.3 + 0.2i`.
#[inline]
#[must_use]
pub const fn c(re: f64, im: f64) -> Complex {
    Complex { re, im }
}

impl Complex {
    /// 0.
    pub const ZERO: Self = c(0.0, 0.0);
    /// 1.
    pub const ONE: Self = c(1.0, 0.0);
    /// i.
    pub const I: Self = c(0.0, 1.0);

    /// A real number.
    #[inline]
    #[must_use]
    pub const fn real(re: f64) -> Self {
        c(re, 0.0)
    }

    /// `r·e^{iφ}` (through `libm`).
    #[inline]
    #[must_use]
    pub fn from_polar(r: f64, phi: f64) -> Self {
        c(r * libm::cos(phi), r * libm::sin(phi))
    }

    /// `e^{iφ}`.
    #[inline]
    #[must_use]
    pub fn cis(phi: f64) -> Self {
        c(libm::cos(phi), libm::sin(phi))
    }

    /// Complex conjugate `z̄`.
    #[inline]
    #[must_use]
    pub const fn conj(self) -> Self {
        c(self.re, -self.im)
    }

    /// `|z|²`.
    #[inline]
    #[must_use]
    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }

    /// `|z|` (as `√|z|²`; our points never come near overflow).
    #[inline]
    #[must_use]
    pub fn abs(self) -> f64 {
        self.norm_sqr().sqrt()
    }

    /// `arg z` in (−π, π] (through `libm::atan2`).
    #[inline]
    #[must_use]
    pub fn arg(self) -> f64 {
        libm::atan2(self.im, self.re)
    }

    /// `z·s` for a real `s`.
    #[inline]
    #[must_use]
    pub fn scale(self, s: f64) -> Self {
        c(self.re * s, self.im * s)
    }

    /// `Re(āb) = a_x b_x + a_y b_y`.
    #[inline]
    #[must_use]
    pub fn dot(self, b: Self) -> f64 {
        self.re * b.re + self.im * b.im
    }

    /// `1/z`.
    #[inline]
    #[must_use]
    pub fn recip(self) -> Self {
        let n = self.norm_sqr();
        c(self.re / n, -self.im / n)
    }

    /// Whether both parts are finite.
    #[inline]
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }

    /// `[re, im]`.
    #[inline]
    #[must_use]
    pub const fn to_array(self) -> [f64; 2] {
        [self.re, self.im]
    }
}

impl From<[f64; 2]> for Complex {
    #[inline]
    fn from(a: [f64; 2]) -> Self {
        c(a[0], a[1])
    }
}

impl Add for Complex {
    type Output = Self;
    #[inline]
    fn add(self, b: Self) -> Self {
        c(self.re + b.re, self.im + b.im)
    }
}

impl AddAssign for Complex {
    #[inline]
    fn add_assign(&mut self, b: Self) {
        *self = *self + b;
    }
}

impl Sub for Complex {
    type Output = Self;
    #[inline]
    fn sub(self, b: Self) -> Self {
        c(self.re - b.re, self.im - b.im)
    }
}

impl SubAssign for Complex {
    #[inline]
    fn sub_assign(&mut self, b: Self) {
        *self = *self - b;
    }
}

impl Neg for Complex {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        c(-self.re, -self.im)
    }
}

impl Mul for Complex {
    type Output = Self;
    #[inline]
    fn mul(self, b: Self) -> Self {
        c(
            self.re * b.re - self.im * b.im,
            self.re * b.im + self.im * b.re,
        )
    }
}

impl MulAssign for Complex {
    #[inline]
    fn mul_assign(&mut self, b: Self) {
        *self = *self * b;
    }
}

impl Mul<f64> for Complex {
    type Output = Self;
    #[inline]
    fn mul(self, s: f64) -> Self {
        self.scale(s)
    }
}

impl Div for Complex {
    type Output = Self;
    /// Textbook division `a·b̄/|b|²`: a fixed sequence, no scaling tricks (our magnitudes are
    /// bounded far from overflow).
    #[inline]
    fn div(self, b: Self) -> Self {
        let n = b.norm_sqr();
        c(
            (self.re * b.re + self.im * b.im) / n,
            (self.im * b.re - self.re * b.im) / n,
        )
    }
}

impl Div<f64> for Complex {
    type Output = Self;
    #[inline]
    fn div(self, s: f64) -> Self {
        c(self.re / s, self.im / s)
    }
}
