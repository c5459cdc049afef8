//! Property tests (proptest) of the κ-generic kernel, one body instantiated per κ
//! (κ ∈ {−1, 0, +1} and a few others: 0.37, −2.5, ±1e-9 for the κ → 0 series).

use kappa_geom::construct::{
    Geodesic, bisector_reflection, bisector_side, geodesic_circle, half_turn, midpoint,
};
use kappa_geom::{Complex, Isometry, Kappa, Parity, SurfaceKind, Twist, c, log};
use proptest::prelude::*;

/// A chart point at metric distance ≤ `max_d` from 0.
fn point(k: f64, max_d: f64) -> impl Strategy<Value = Complex> {
    (0.0..max_d, -3.2f64..3.2)
        .prop_map(move |(d, phi)| Complex::from_polar(Kappa::new(k).chart_radius(d), phi))
}

fn isometry(k: f64) -> impl Strategy<Value = Isometry> {
    (point(k, 2.0), -7.0f64..7.0, any::<bool>()).prop_map(move |(a, t, odd)| {
        Isometry::from_pose(
            Kappa::new(k),
            a,
            t,
            if odd { Parity::Odd } else { Parity::Even },
        )
    })
}

fn twist() -> impl Strategy<Value = Twist> {
    (-3.0f64..3.0, -2.0f64..2.0, -2.0f64..2.0).prop_map(|(w, x, y)| Twist::new(w, c(x, y)))
}

macro_rules! kernel_properties {
    ($name:ident, $k:expr) => {
        mod $name {
            use super::*;
            const K: f64 = $k;
            /// Distances to test at: κ > 0 stays well inside the antipodal distance π/√κ.
            fn max_d() -> f64 { if K > 0.0 { 1.2 / K.sqrt() } else { 2.5 } }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(256))]

                #[test]
                fn distance_is_isometry_invariant(a in point(K, max_d()), b in point(K, max_d()), g in isometry(K)) {
                    let k = Kappa::new(K);
                    let d = k.distance(a, b);
                    let d2 = k.distance(g.apply(k, a), g.apply(k, b));
                    prop_assert!((d - d2).abs() <= 1e-11 * d.max(1.0), "{d} vs {d2}");
                }

                #[test]
                fn triangle_inequality(a in point(K, max_d()), b in point(K, max_d()), x in point(K, max_d())) {
                    let k = Kappa::new(K);
                    prop_assert!(k.distance(a, b) <= k.distance(a, x) + k.distance(x, b) + 1e-12);
                }

                #[test]
                fn exp_log_round_trip(xi in twist(), t in -1.0f64..1.0) {
                    let k = Kappa::new(K);
                    // Stay below the first conjugate point (|angle| < π): log is the principal branch.
                    let delta = 0.25 * (xi.omega * xi.omega + K * xi.v.norm_sqr());
                    prop_assume!(delta * t * t < 2.0);
                    let g = xi.exp(k, t);
                    prop_assert!((g.det(k) - 1.0).abs() < 1e-13);
                    let back = log(k, g);
                    prop_assert!((back.omega - t * xi.omega).abs() < 1e-11, "{back:?} vs {xi:?}·{t}");
                    prop_assert!((back.v - xi.v.scale(t)).abs() < 1e-11, "{back:?} vs {xi:?}·{t}");
                }

                #[test]
                fn log_exp_round_trip(g in isometry(K)) {
                    let k = Kappa::new(K);
                    let g = Isometry::new(g.alpha, g.beta); // orientation preserving part
                    let back = log(k, g).exp(k, 1.0);
                    let same = (back.alpha - g.alpha).abs() + (back.beta - g.beta).abs();
                    let opposite = (back.alpha + g.alpha).abs() + (back.beta + g.beta).abs();
                    prop_assert!(same.min(opposite) < 1e-10, "{back:?} vs {g:?}");
                }

                #[test]
                fn inverse_is_identity(g in isometry(K), z in point(K, max_d())) {
                    let k = Kappa::new(K);
                    let id = g.inverse().compose(k, g);
                    prop_assert_eq!(id.parity, Parity::Even);
                    prop_assert!(id.beta.abs() < 1e-12 && (id.alpha.re.abs() - 1.0).abs() < 1e-12, "{id:?}");
                    let back = g.inverse().apply(k, g.apply(k, z));
                    prop_assert!((back - z).abs() < 1e-11 * z.abs().max(1.0));
                }

                #[test]
                fn product_is_composition(g in isometry(K), h in isometry(K), z in point(K, max_d())) {
                    let k = Kappa::new(K);
                    let lhs = g.compose(k, h).apply(k, z);
                    let rhs = g.apply(k, h.apply(k, z));
                    prop_assert!((lhs - rhs).abs() < 1e-10 * rhs.abs().max(1.0), "{lhs:?} vs {rhs:?}");
                }

                #[test]
                fn pose_round_trip(a in point(K, max_d()), t in -3.1f64..3.1, odd in any::<bool>()) {
                    let k = Kappa::new(K);
                    let parity = if odd { Parity::Odd } else { Parity::Even };
                    let (a2, t2, p2) = Isometry::from_pose(k, a, t, parity).to_pose();
                    prop_assert!((a2 - a).abs() < 1e-13 * a.abs().max(1.0));
                    prop_assert!((t2 - t).abs() < 1e-13);
                    prop_assert_eq!(p2, parity);
                }

                #[test]
                fn push_forward_keeps_energy(g in isometry(K), q in point(K, max_d()), vx in -2.0f64..2.0, vy in -2.0f64..2.0) {
                    let k = Kappa::new(K);
                    let v = c(vx, vy);
                    let p = v.scale(8.0 / (k.w(q) * k.w(q)));
                    let q2 = g.apply(k, q);
                    let v2 = g.push_velocity(k, q, v);
                    let p2 = g.push_momentum(k, q, p);
                    let speed = |q: Complex, v: Complex| k.lambda(q) * v.abs();
                    prop_assert!((speed(q2, v2) - speed(q, v)).abs() < 1e-10 * speed(q, v).max(1.0));
                    let e = |q: Complex, p: Complex| p.norm_sqr() * k.w(q) * k.w(q) / 16.0;
                    prop_assert!((e(q2, p2) - e(q, p)).abs() < 1e-10 * e(q, p).max(1.0));
                }

                #[test]
                fn midpoint_halves(a in point(K, max_d()), b in point(K, max_d())) {
                    let k = Kappa::new(K);
                    let m = midpoint(k, a, b);
                    let d = k.distance(a, b);
                    prop_assert!((k.distance(a, m) - d / 2.0).abs() < 1e-11 * d.max(1.0));
                    prop_assert!((k.distance(m, b) - d / 2.0).abs() < 1e-11 * d.max(1.0));
                }

                #[test]
                fn half_turn_and_reflection_swap(a in point(K, max_d()), z in point(K, max_d())) {
                    let k = Kappa::new(K);
                    prop_assume!(a.abs() > 1e-6);
                    prop_assert!(half_turn(k, a, Complex::ZERO).abs() > 0.0);
                    prop_assert!((half_turn(k, a, a)).abs() < 1e-12);
                    prop_assert!((bisector_reflection(k, a, Complex::ZERO) - a).abs() < 1e-11 * a.abs().max(1.0));
                    // σ_a is an isometry that swaps the sides of the bisector.
                    let s = bisector_reflection(k, a, z);
                    prop_assert!((k.distance(s, a) - k.distance(z, Complex::ZERO)).abs() < 1e-9);
                    let side = bisector_side(k, a, z);
                    let side_s = bisector_side(k, a, s);
                    prop_assert!(side * side_s <= 1e-9, "{side} {side_s}");
                }

                #[test]
                fn circle_points_are_at_radius(o in point(K, max_d()), r in 0.05f64..1.5, phi in -3.2f64..3.2) {
                    let k = Kappa::new(K);
                    let Some(circle) = geodesic_circle(k, o, r) else { return Ok(()); };
                    let z = circle.centre + Complex::from_polar(circle.radius, phi);
                    prop_assume!(k.in_chart(z));
                    prop_assert!((k.distance(o, z) - r).abs() < 1e-9 * r.max(1.0), "d = {}", k.distance(o, z));
                }

                #[test]
                fn distance_to_geodesic(a in point(K, max_d()), b in point(K, max_d()), s in -0.5f64..1.5) {
                    let k = Kappa::new(K);
                    prop_assume!(k.distance(a, b) > 1e-3);
                    let Some(line) = Geodesic::through(k, a, b) else { return Ok(()); };
                    // Points on the geodesic through a, b (by the exp map from a toward b) are at distance 0.
                    let pose = Isometry::translation_to(k, a);
                    let local = pose.inverse().apply(k, b);
                    let dir = local.scale(1.0 / local.abs());
                    let on = pose.apply(k, dir.scale(k.chart_radius(s * k.distance(a, b))));
                    prop_assert!(line.signed_distance(k, on).abs() < 1e-10);
                    prop_assert!(line.signed_distance(k, a).abs() < 1e-10);
                }

                #[test]
                fn klein_round_trip(z in point(K, max_d())) {
                    let k = Kappa::new(K);
                    prop_assume!((1.0 - K * z.norm_sqr()).abs() > 1e-6);
                    let back = k.from_klein(k.to_klein(z));
                    if K * z.norm_sqr() < 1.0 {
                        prop_assert!((back - z).abs() < 1e-12 * z.abs().max(1.0));
                    }
                }
            }
        }
    };
}

kernel_properties!(hyperbolic, -1.0);
kernel_properties!(flat, 0.0);
kernel_properties!(elliptic, 1.0);
kernel_properties!(k_0_37, 0.37);
kernel_properties!(k_neg_2_5, -2.5);
kernel_properties!(k_tiny_pos, 1e-9);
kernel_properties!(k_tiny_neg, -1e-9);

/// Twists `(ω, v)` with small positions, for interpolation across edges.
fn motion() -> impl Strategy<Value = (f64, f64, f64, f64, f64)> {
    (
        -0.8f64..0.8,
        -0.8f64..0.8,
        -3.2f64..3.2,
        -2.0f64..2.0,
        0.05f64..1.5,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// On every surface, interpolating two reduced snapshots of a body moving at constant (ω, v)
    /// reproduces the motion (even across glued edges and the RP² mirror).
    #[test]
    fn interpolation_is_exact_for_constant_twists((x, y, theta, omega, speed) in motion(), which in 0usize..3, t in 0.0f64..1.0) {
        let kind = SurfaceKind::ALL[which];
        let s = kind.surface();
        let k = s.kappa;
        let start = Isometry::from_pose(k, c(x, y).scale(s.chart_circumradius), theta, Parity::Even);
        let Ok(p0) = s.try_reduce_pose(start) else { return Ok(()); };
        let xi = Twist::new(omega, c(speed, 0.0));
        let dt = 0.1;
        let p1 = s.reduce_pose(p0.value.compose(k, xi.exp(k, dt))).value;
        let want = s.reduce_pose(p0.value.compose(k, xi.exp(k, t * dt))).value;
        let got = s.interpolate(p0.value, p1, t);
        let d = s.distance_reduced(got.position(), want.position());
        prop_assert!(d < 1e-10, "{kind}: position off by {d}");
        prop_assert_eq!(got.parity, want.parity);
        let dh = kappa_geom::wrap_angle(got.heading() - want.heading()).abs();
        prop_assert!(dh < 1e-9, "{kind}: heading off by {dh}");
    }

    /// Reduction of any pose lands in D and the deck element maps back.
    #[test]
    fn pose_reduction_lands_in_domain(x in -0.999f64..0.999, y in -0.999f64..0.999, theta in -3.2f64..3.2, odd in any::<bool>(), which in 0usize..3) {
        let kind = SurfaceKind::ALL[which];
        let s = kind.surface();
        let k = s.kappa;
        let scale = if kind == SurfaceKind::Genus2 { 0.7 } else { 3.0 };
        let z = c(x, y).scale(scale);
        let p = Isometry::from_pose(k, z, theta, if odd { Parity::Odd } else { Parity::Even });
        let r = s.try_reduce_pose(p).expect("reduces");
        prop_assert!(s.contains(r.value.position()));
        let back = r.deck.inverse().compose(k, r.value);
        prop_assert!((back.position() - z).abs() < 1e-9);
        prop_assert_eq!(back.parity, p.parity);
    }
}
