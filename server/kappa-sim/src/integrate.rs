//! Integrators (GEOMETRY.md §5, §6): the exact geodesic flow, the ship's body-frame Strang
//! splitting, and, for comparison, the corrected chart variational integrators VI1 (§6.1) and
//! VImid (§6.2) and RK4 on the geodesic equation.
//!
//! Chart state: position `q`, chart velocity `q̇`, chart momentum `p = 8q̇/w²` (mass 2, so the
//! energy `H = |p|²w²/16` is the squared metric speed). Every formula keeps a fixed operation
//! order and uses only `+ − × ÷ √` (VI1, VImid, RK4) or the `libm` crate (exp), so a replay gives
//! the same bits on every platform.

use kappa_geom::{Complex, Isometry, Kappa, Twist, c};

/// The integrator of free bodies, a match option.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// `P ← P·exp(hξ)`: exact, symplectic, commutes with the deck maps (§6.4). The default.
    #[default]
    Exact,
    /// The seed paper's variational integrator with the corrected momentum (§6.1), first order.
    Vi1,
    /// The midpoint variational integrator (§6.2), second order, symmetric.
    ViMid,
    /// Classical RK4 on `q̈ = 2κ q̄ q̇²/w`, fourth order, not symplectic.
    Rk4,
}

impl Integrator {
    /// All four, in a fixed order (also their wire codes 0…3).
    pub const ALL: [Self; 4] = [Self::Exact, Self::Vi1, Self::ViMid, Self::Rk4];

    /// A short name: `exact`, `vi1`, `vimid`, `rk4`.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Vi1 => "vi1",
            Self::ViMid => "vimid",
            Self::Rk4 => "rk4",
        }
    }

    /// The wire code (replay header).
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            Self::Exact => 0,
            Self::Vi1 => 1,
            Self::ViMid => 2,
            Self::Rk4 => 3,
        }
    }

    /// From a wire code; `None` if unknown.
    #[must_use]
    pub const fn from_code(b: u8) -> Option<Self> {
        match b {
            0 => Some(Self::Exact),
            1 => Some(Self::Vi1),
            2 => Some(Self::ViMid),
            3 => Some(Self::Rk4),
            _ => None,
        }
    }
}

/// VImid's fixed point stops when Δ changes by at most this times |Δ| (§6.2).
pub const VIMID_TOLERANCE: f64 = 1e-15;
/// … or when the change stops shrinking while already below this times |Δ| (round-off floor).
pub const VIMID_FLOOR: f64 = 1e-12;
/// … or after this many iterations.
pub const VIMID_MAX_ITERATIONS: u32 = 30;

/// Chart momentum from chart velocity: `p = 8q̇/w(q)²`.
#[inline]
#[must_use]
pub fn momentum(k: Kappa, q: Complex, qdot: Complex) -> Complex {
    let w = k.w(q);
    qdot.scale(8.0 / (w * w))
}

/// Chart velocity from chart momentum: `q̇ = p·w(q)²/8`.
#[inline]
#[must_use]
pub fn velocity(k: Kappa, q: Complex, p: Complex) -> Complex {
    let w = k.w(q);
    p.scale(w * w / 8.0)
}

/// The energy `H = |p|²w²/16` (= squared metric speed).
#[inline]
#[must_use]
pub fn energy(k: Kappa, q: Complex, p: Complex) -> f64 {
    let w = k.w(q);
    p.norm_sqr() * w * w / 16.0
}

/// One step of VI1 (§6.1, closed form): `u = hw²p/8`, `f = 2κ/w`, `A = f|q|²`,
/// `B = 1 + 2f Re(ūq)`, `C = f|u|²`, `μ = 2C/(B + √(B² − 4AC))`, `Δ = u − μq`, `q' = q + Δ`,
/// `p' = 8Δ/(hw²)`.
#[must_use]
pub fn vi1_step(k: Kappa, q: Complex, p: Complex, h: f64) -> (Complex, Complex) {
    let w = k.w(q);
    let u = p.scale(h * w * w / 8.0);
    let f = 2.0 * k.value() / w;
    let a = f * q.norm_sqr();
    let b = 1.0 + 2.0 * f * u.dot(q);
    let cc = f * u.norm_sqr();
    let mu = 2.0 * cc / (b + (b * b - 4.0 * a * cc).sqrt());
    let delta = u - q.scale(mu);
    (q + delta, delta.scale(8.0 / (h * w * w)))
}

/// One step of VImid (§6.2): solve `p = (8/(hW²))(Δ + κ|Δ|²q̄/W)`, `q̄ = q + Δ/2`, `W = w(q̄)`, by
/// the fixed point `Δ ← (hW²/8)p − (κ|Δ|²/W)q̄` from `Δ₀ = hw(q)²p/8`; then
/// `p' = 16Δ/(hW²) − p`. Returns `(q', p', iterations)`.
#[must_use]
pub fn vimid_step(k: Kappa, q: Complex, p: Complex, h: f64) -> (Complex, Complex, u32) {
    let kv = k.value();
    let w0 = k.w(q);
    let mut delta = p.scale(h * w0 * w0 / 8.0);
    let mut last_change = f64::INFINITY;
    let mut iterations = 0;
    while iterations < VIMID_MAX_ITERATIONS {
        iterations += 1;
        let qbar = q + delta.scale(0.5);
        let ww = k.w(qbar);
        let next = p.scale(h * ww * ww / 8.0) - qbar.scale(kv * delta.norm_sqr() / ww);
        let change = (next - delta).abs();
        let size = next.abs();
        delta = next;
        if change <= VIMID_TOLERANCE * size
            || (change >= last_change && change <= VIMID_FLOOR * size)
        {
            break;
        }
        last_change = change;
    }
    let qbar = q + delta.scale(0.5);
    let ww = k.w(qbar);
    (q + delta, delta.scale(16.0 / (h * ww * ww)) - p, iterations)
}

/// The geodesic equation `q̈ = 2κ q̄ q̇²/w` (the Euler–Lagrange equation of `L = 4|q̇|²/w²`).
#[inline]
#[must_use]
pub fn geodesic_acceleration(k: Kappa, q: Complex, qdot: Complex) -> Complex {
    (q.conj() * qdot * qdot).scale(2.0 * k.value() / k.w(q))
}

/// One classical RK4 step of the geodesic equation on `(q, q̇)`.
#[must_use]
pub fn rk4_step(k: Kappa, q: Complex, qdot: Complex, h: f64) -> (Complex, Complex) {
    let acc = |q, v| geodesic_acceleration(k, q, v);
    let half = 0.5 * h;
    let (k1q, k1v) = (qdot, acc(q, qdot));
    let (k2q, k2v) = {
        let v = qdot + k1v.scale(half);
        (v, acc(q + k1q.scale(half), v))
    };
    let (k3q, k3v) = {
        let v = qdot + k2v.scale(half);
        (v, acc(q + k2q.scale(half), v))
    };
    let (k4q, k4v) = {
        let v = qdot + k3v.scale(h);
        (v, acc(q + k3q.scale(h), v))
    };
    let sixth = h / 6.0;
    (
        q + (k1q + k2q.scale(2.0) + k3q.scale(2.0) + k4q).scale(sixth),
        qdot + (k1v + k2v.scale(2.0) + k3v.scale(2.0) + k4v).scale(sixth),
    )
}

/// The chart velocity of a body at `pose` moving with body velocity `v` (metric, body frame):
/// the chart velocity at the body origin is `v/2` (λ(0) = 2), pushed forward by the pose.
#[inline]
#[must_use]
pub fn chart_velocity(k: Kappa, pose: Isometry, v: Complex) -> Complex {
    pose.push_velocity(k, Complex::ZERO, v.scale(0.5))
}

/// The pose at chart point `q` with parity of `like` whose body velocity `v` has chart velocity
/// along `qdot`: heading `arg q̇ − arg v` (even) or `arg q̇ + arg v` (odd, e₂ ↦ −ie^{iθ}).
#[must_use]
pub fn pose_along(k: Kappa, q: Complex, qdot: Complex, v: Complex, like: Isometry) -> Isometry {
    let theta = if like.parity.is_odd() {
        qdot.arg() + v.arg()
    } else {
        qdot.arg() - v.arg()
    };
    Isometry::from_pose(k, q, theta, like.parity)
}

/// [`renormalize`] takes its Newton step only when `|det − 1|` is below this.
pub const RENORMALIZE_NEWTON_LIMIT: f64 = 1e-8;

/// Renormalise `(α, β)` to `|α|² + κ|β|² = 1`, for an element normalised up to round-off (a
/// product of normalised elements, as after every step): one Newton step for `1/√det`,
/// `s = 1 − (det − 1)/2`, whose error `3(det − 1)²/8` is below 1e-30 there. Only `+ − ×`, so it
/// is cheaper than `√` and `÷` on the hot path, and bit-reproducible. Falls back to
/// [`Isometry::renormalized`] when `|det − 1| > RENORMALIZE_NEWTON_LIMIT`.
#[inline]
#[must_use]
pub fn renormalize(k: Kappa, p: Isometry) -> Isometry {
    let e = p.det(k) - 1.0;
    if !(e.abs() <= RENORMALIZE_NEWTON_LIMIT) {
        return p.renormalized(k);
    }
    let s = 1.0 - 0.5 * e;
    Isometry::with_parity(p.alpha.scale(s), p.beta.scale(s), p.parity)
}

/// Below this `|x|` ([`drift`]) the series is used instead of `libm`.
pub const DRIFT_SERIES_THRESHOLD: f64 = 1e-3;

/// `exp(h·(0, v))`, the geodesic drift of §5 with ω = 0: `(C(x), h·Ŝ(x)·v/2)`, `x = κ|v|²h²/4`.
/// Game speeds give |x| ≤ 2e-4, where five series terms are exact to far below one ulp
/// (remainder ≤ x⁵/10! ≈ 1e-25), so the hot path needs no transcendental; larger |x| goes
/// through [`Twist::exp`]. Bit-reproducible: a fixed sequence of `+ − ×`.
#[inline]
#[must_use]
pub fn drift(k: Kappa, v: Complex, h: f64) -> Isometry {
    let x = 0.25 * k.value() * v.norm_sqr() * h * h;
    if x.abs() >= DRIFT_SERIES_THRESHOLD {
        return Twist::new(0.0, v).exp(k, h);
    }
    // cos√x = Σ (−x)ⁿ/(2n)!, sin√x/√x = Σ (−x)ⁿ/(2n+1)!, n ≤ 4.
    let cc = 1.0 - x * (0.5 - x * (1.0 / 24.0 - x * (1.0 / 720.0 - x * (1.0 / 40_320.0))));
    let sh = 1.0 - x * (1.0 / 6.0 - x * (1.0 / 120.0 - x * (1.0 / 5040.0 - x * (1.0 / 362_880.0))));
    Isometry::new(c(cc, 0.0), v.scale(0.5 * h * sh))
}

/// The step element `exp(h·(0, v))` of a free body (constant while it is free: cache it);
/// see [`drift`].
#[inline]
#[must_use]
pub fn free_step_element(k: Kappa, v: Complex, h: f64) -> Isometry {
    drift(k, v, h)
}

/// One step of a free body (ω = 0) at `pose` with body velocity `v`, by `integrator`; `step` is
/// the cached [`free_step_element`] (used by [`Integrator::Exact`] only). Returns the new pose
/// (renormalised, not reduced) and body velocity. The exact flow keeps `v` bit for bit; the chart
/// integrators map `(pose, v)` to `(q, p)` or `(q, q̇)`, step, and map back keeping the direction
/// of `v` in the body frame and taking the new metric speed from the new state.
#[inline]
#[must_use]
pub fn free_step(
    k: Kappa,
    integrator: Integrator,
    pose: Isometry,
    v: Complex,
    step: Isometry,
    h: f64,
) -> (Isometry, Complex) {
    if integrator == Integrator::Exact {
        return (renormalize(k, pose.mul_raw(k, step)), v);
    }
    let speed = v.abs();
    if speed == 0.0 {
        return (pose, v);
    }
    let q = pose.position();
    let qdot = chart_velocity(k, pose, v);
    let (q1, qdot1) = match integrator {
        Integrator::Vi1 => {
            let (q1, p1) = vi1_step(k, q, momentum(k, q, qdot), h);
            (q1, velocity(k, q1, p1))
        }
        Integrator::ViMid => {
            let (q1, p1, _) = vimid_step(k, q, momentum(k, q, qdot), h);
            (q1, velocity(k, q1, p1))
        }
        Integrator::Rk4 | Integrator::Exact => rk4_step(k, q, qdot, h),
    };
    let new_speed = k.lambda(q1) * qdot1.abs();
    (
        pose_along(k, q1, qdot1, v, pose),
        v.scale(new_speed / speed),
    )
}

/// The per-tick constants of a ship's turn: the half-turn pose factor `(e^{ihω/4}, 0)` and the
/// body-velocity rotation `e^{−ihω/2}` of one Strang half step, for a turn rate ω.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnStep {
    /// `(e^{ihω/4}, 0)`, applied on the right before and after the drift.
    pub pose: Isometry,
    /// `e^{−ihω/2}`, applied to the body velocity with each pose factor.
    pub velocity: Complex,
}

impl TurnStep {
    /// The factors for turn rate `omega` (rad/s) and tick `h` (s).
    #[must_use]
    pub fn new(omega: f64, h: f64) -> Self {
        Self {
            pose: Isometry::new(Complex::cis(0.25 * h * omega), Complex::ZERO),
            velocity: Complex::cis(-0.5 * h * omega),
        }
    }
}

/// Clamp a body velocity to a speed cap (scaling, direction kept).
#[inline]
#[must_use]
pub fn clamp_speed(u: Complex, cap: f64) -> Complex {
    let s2 = u.norm_sqr();
    if s2 > cap * cap {
        u.scale(cap / s2.sqrt())
    } else {
        u
    }
}

/// One tick of the ship integrator (GEOMETRY.md §6.7), body frame, Strang splitting:
/// 1. turn `P ← P·(e^{ihω/4}, 0)`, `u ← u e^{−ihω/2}`; 2. `u ← u + (h/2)a`;
/// 3. drift `P ← P·exp(h(0,u))`; 4. `u ← u + (h/2)a`; 5. = 1; 6. renormalise P
///    ([`renormalize`]); the caller reduces.
///
/// `thrust` is the acceleration along the nose (metric units/s²), and the speed is clamped to
/// `cap` after each half kick. Right products conjugate the factor when
/// the pose is mirrored (inside [`Isometry::compose`]), so the controls act in the ship's own
/// frame: a positive ω turns it toward its own left, whatever its parity.
#[must_use]
pub fn ship_step(
    k: Kappa,
    pose: Isometry,
    u: Complex,
    turn: TurnStep,
    thrust: f64,
    cap: f64,
    h: f64,
) -> (Isometry, Complex) {
    let kick = c(0.5 * h * thrust, 0.0);
    let p = pose.mul_raw(k, turn.pose);
    let u = clamp_speed(u * turn.velocity + kick, cap);
    let p = p.mul_raw(k, drift(k, u, h));
    let u = clamp_speed(u + kick, cap);
    // Step 6: renormalise once, after the three factors.
    (renormalize(k, p.mul_raw(k, turn.pose)), u * turn.velocity)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[track_caller]
    fn close_c(a: Complex, b: Complex, tol: f64, what: &str) {
        let d = (a - b).abs();
        assert!(
            d <= tol * b.abs().max(1.0),
            "{what}: got {a:?}, want {b:?}, diff {d:e} > tol {tol:e}"
        );
    }

    /// §9 golden values: VI1 at κ=+1 and VImid at κ=−1 from q=0.3+0.2i, p=4e^{i}/(1+κ|q|²).
    #[test]
    fn golden_vi1_vimid() {
        let q = c(0.3, 0.2);
        let h = 1.0 / 60.0;
        let k = Kappa::ELLIPTIC;
        let p = Complex::cis(1.0).scale(4.0 / k.w(q));
        let (q1, p1) = vi1_step(k, q, p, h);
        close_c(q1, c(0.305041274607419, 0.207892803702826), 1e-14, "VI1 q'");
        close_c(p1, c(1.89506759461278, 2.96698706034646), 1e-13, "VI1 p'");
        let k = Kappa::HYPERBOLIC;
        let p = Complex::cis(1.0).scale(4.0 / k.w(q));
        let (q1, p1, n) = vimid_step(k, q, p, h);
        close_c(
            q1,
            c(0.303913775685999, 0.206079243202726),
            1e-14,
            "VImid q'",
        );
        close_c(p1, c(2.50735210332412, 3.8844344877209), 1e-13, "VImid p'");
        assert!(n <= 10, "VImid took {n} iterations");
    }

    /// At κ = 0 every scheme is the straight line at constant velocity.
    #[test]
    fn flat_schemes_agree() {
        let k = Kappa::FLAT;
        let pose = Isometry::from_pose(k, c(0.1, -0.2), 0.7, kappa_geom::Parity::Even);
        let v = c(0.9, 0.3);
        let step = free_step_element(k, v, 1.0 / 60.0);
        let (exact, _) = free_step(k, Integrator::Exact, pose, v, step, 1.0 / 60.0);
        for integ in [Integrator::Vi1, Integrator::ViMid, Integrator::Rk4] {
            let (p, v1) = free_step(k, integ, pose, v, step, 1.0 / 60.0);
            close_c(p.position(), exact.position(), 1e-15, integ.as_str());
            close_c(v1, v, 1e-15, "speed kept");
        }
    }

    /// The Newton renormalisation equals the kernel's to round-off on products of normalised
    /// elements, and leaves `det` at 1 to round-off.
    #[test]
    fn renormalize_matches_kernel() {
        for kind in kappa_geom::SurfaceKind::ALL {
            let k = kind.kappa();
            let mut p = Isometry::from_pose(k, c(0.3, -0.2), 0.4, kappa_geom::Parity::Odd);
            let g = Twist::new(0.9, c(0.7, 0.2)).exp(k, 1.0 / 60.0);
            for _ in 0..10_000 {
                let raw = p.mul_raw(k, g);
                let a = renormalize(k, raw);
                let b = raw.renormalized(k);
                assert!((a.alpha - b.alpha).abs() <= 4e-16 * a.alpha.abs().max(1.0));
                assert!((a.beta - b.beta).abs() <= 4e-16 * a.beta.abs().max(1.0));
                let scale = a.alpha.norm_sqr() + a.beta.norm_sqr();
                assert!((a.det(k) - 1.0).abs() < 2e-15 * scale, "det {}", a.det(k));
                p = a;
            }
            // Far from normalised: the exact fallback.
            let q = Isometry::new(c(2.0, 0.0), Complex::ZERO);
            assert_eq!(renormalize(k, q), q.renormalized(k));
        }
    }

    /// The drift series equals the kernel's `exp` to round-off, on both sides of the threshold.
    #[test]
    fn drift_matches_exp() {
        for kv in [-1.0, 0.0, 1.0, 0.37, -2.5] {
            let k = Kappa::new(kv);
            for speed in [0.0, 0.01, 0.25, 0.8, 2.2, 5.0, 40.0, 200.0] {
                let v = Complex::from_polar(speed, 0.7);
                for h in [1.0 / 30.0, 1.0 / 60.0, 1.0 / 120.0] {
                    let a = drift(k, v, h);
                    let b = Twist::new(0.0, v).exp(k, h);
                    let tol = 4e-16 * (1.0 + a.alpha.abs() + a.beta.abs());
                    assert!((a.alpha - b.alpha).abs() <= tol, "α κ={kv} |v|={speed}");
                    assert!((a.beta - b.beta).abs() <= tol, "β κ={kv} |v|={speed}");
                }
            }
        }
    }

    /// The Strang step keeps |u| without thrust and turns left in the body frame.
    #[test]
    fn ship_step_turns_left_in_body_frame() {
        for kind in kappa_geom::SurfaceKind::ALL {
            let k = kind.kappa();
            for parity in [kappa_geom::Parity::Even, kappa_geom::Parity::Odd] {
                let pose = Isometry::from_pose(k, c(0.2, 0.1), 0.3, parity);
                let turn = TurnStep::new(3.0, 1.0 / 60.0);
                let (p1, u1) = ship_step(k, pose, Complex::ZERO, turn, 0.0, 1.0, 1.0 / 60.0);
                assert_eq!(u1, Complex::ZERO);
                let rel = kappa_geom::log(k, pose.inverse().compose(k, p1));
                assert!((rel.omega - 3.0 / 60.0).abs() < 1e-12, "{rel:?}");
            }
        }
    }
}
