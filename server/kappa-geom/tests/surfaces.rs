//! The three closed surfaces as data (GEOMETRY.md §7): constants, gluing, reduction, ghosts,
//! distances, Gauss–Bonnet.

mod support;

use core::f64::consts::{PI, SQRT_2, TAU};

use kappa_geom::{Complex, Isometry, Kappa, Parity, Surface, SurfaceKind, c};
use support::{close, close_rel};

/// A small fixed generator for sweeps (SplitMix64).
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random point of the chart disk (radius < 0.999), reduced into `s`'s domain.
    fn reduced_point(&mut self, s: &Surface) -> Complex {
        let z = Complex::from_polar(0.999 * self.unit(), TAU * self.unit());
        s.try_reduce_point(z).expect("reduces").value
    }
}

#[test]
fn constants() {
    let t = SurfaceKind::Torus.surface();
    close_rel(t.area, 4.0 * SQRT_2, 1e-15, "torus area");
    close_rel(
        t.chart_circumradius,
        0.840896415254,
        1e-12,
        "torus corner radius",
    );
    let e = SurfaceKind::Elliptic.surface();
    close_rel(e.area, TAU, 1e-15, "RP² area");
    let g = SurfaceKind::Genus2.surface();
    close_rel(g.area, 4.0 * PI, 1e-15, "octagon area");
    close_rel(g.circumradius, 2.448452447678, 1e-12, "circumradius");
    close_rel(g.inradius, 1.528570919481, 1e-12, "inradius");
    close_rel(
        g.chart_circumradius,
        0.840896415254,
        1e-12,
        "vertex chart radius",
    );
    // g_j(0) = 0.910179721124·e^{ijπ/4}; translation length ℓ = 2 arcosh(1+√2).
    for (j, side) in g.sides.iter().enumerate() {
        let p = side.pairing.position();
        close(p.abs(), 0.910179721124, 1e-12, "g_j(0)");
        close(p.arg(), wrap(j as f64 * PI / 4.0), 1e-12, "arg g_j(0)");
        close(g.kappa.distance_from_origin(p), 3.057141838962, 1e-12, "ℓ");
    }
    for s in [t, e, g] {
        // Gauss–Bonnet with the stored constants: κ·A = 2πχ (κ ≠ 0), χ = 0 for the flat torus.
        if s.kappa.value() != 0.0 {
            close_rel(
                s.kappa.value() * s.area,
                TAU * f64::from(s.chi),
                1e-14,
                "κA = 2πχ",
            );
        } else {
            assert_eq!(s.chi, 0);
        }
    }
}

/// `chart_box_half` is a chart square around 0 that holds D: every point of D lies in it, and
/// it is not loose (D reaches its inscribed circle: the torus' corners, the disk's rim, the
/// octagon's vertices).
#[test]
fn chart_box_holds_the_domain() {
    let mut rng = Rng(3);
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let h = s.chart_box_half;
        let mut farthest = 0.0_f64;
        for _ in 0..20_000 {
            let z = rng.reduced_point(s);
            assert!(
                z.re.abs() <= h * (1.0 + 1e-12) && z.im.abs() <= h * (1.0 + 1e-12),
                "{kind}: {z:?} of D outside the box of half side {h}"
            );
            farthest = farthest.max(z.abs());
        }
        assert!(
            farthest > 0.95 * h,
            "{kind}: D reaches only {farthest} of {h}"
        );
    }
    assert_eq!(
        SurfaceKind::Torus.surface().chart_box_half,
        kappa_geom::surface::TORUS_HALF_SIDE
    );
}

fn wrap(t: f64) -> f64 {
    kappa_geom::wrap_angle(t)
}

/// Gauss–Bonnet by quadrature: D is star-shaped from 0, so `A = ∫ 2ρ(φ)²/(1+κρ(φ)²) dφ` with
/// ρ(φ) the chart radius of the boundary, found by bisection on the side tests.
#[test]
fn areas_by_quadrature() {
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa.value();
        let n = 32_768;
        let mut area = 0.0;
        for i in 0..n {
            let phi = (i as f64 + 0.5) * TAU / n as f64;
            let dir = Complex::cis(phi);
            let (mut lo, mut hi) = (0.0, 1.5 * s.chart_circumradius);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if s.side_excess(dir.scale(mid)) <= 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            let rho = 0.5 * (lo + hi);
            area += 2.0 * rho * rho / (1.0 + k * rho * rho) * TAU / n as f64;
        }
        close_rel(area, s.area, 1e-6, &format!("{kind} area by quadrature"));
        if k != 0.0 {
            close_rel(k * area, TAU * f64::from(s.chi), 1e-6, "Gauss–Bonnet");
        }
    }
}

#[test]
fn octagon_neighbours() {
    let s = SurfaceKind::Genus2.surface();
    let k = s.kappa;
    assert_eq!(s.neighbours.len(), 48, "8 across edges + 40 at vertices");
    // Closed under inverses.
    for g in &s.neighbours {
        let inv = g.inverse();
        assert!(
            s.neighbours
                .iter()
                .any(|h| (h.position() - inv.position()).abs() < 1e-9),
            "inverse of {g:?} missing"
        );
    }
    // Each touches D: it maps some vertex of D to a vertex of D (tiles at vertices), and every
    // vertex has 8 tiles around it (D and 7 neighbours).
    let vertices: Vec<Complex> = (0..8)
        .map(|j| Complex::from_polar(2f64.powf(-0.25), PI / 8.0 + j as f64 * PI / 4.0))
        .collect();
    for v in &vertices {
        let around = s
            .neighbours
            .iter()
            .filter(|g| {
                let w = g.inverse().apply(k, *v);
                vertices.iter().any(|u| (*u - w).abs() < 1e-9)
            })
            .count();
        assert_eq!(around, 7, "tiles around vertex {v:?}");
    }
    // The relation g₀g₃g₆g₁g₄g₇g₂g₅ = I.
    let g = |j: usize| s.sides[j].pairing;
    let mut p = Isometry::IDENTITY;
    for j in [0, 3, 6, 1, 4, 7, 2, 5] {
        p = p.compose(k, g(j));
    }
    assert!(
        p.beta.abs() < 1e-12 && (p.alpha.abs() - 1.0).abs() < 1e-12,
        "relation: {p:?}"
    );
}

/// Reduce 1e5 random points per surface: each lands in D and the recorded deck element maps it
/// back to the input.
#[test]
fn reduction_sweep() {
    let mut rng = Rng(7);
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        let mut max_steps_err: f64 = 0.0;
        for _ in 0..100_000 {
            let z = match kind {
                // the whole disk up to d(0, z) ≈ 14.9 (|z| ≤ 1 − 1e-6)
                SurfaceKind::Genus2 => {
                    Complex::from_polar((1.0 - 1e-6) * rng.unit().sqrt(), TAU * rng.unit())
                }
                _ => c(10.0 * rng.unit() - 5.0, 10.0 * rng.unit() - 5.0),
            };
            let r = s.try_reduce_point(z).expect("reduces");
            assert!(
                s.contains(r.value),
                "{kind}: {z:?} → {:?} not in D",
                r.value
            );
            let back = r.deck.inverse().apply(k, r.value);
            let scale = if kind == SurfaceKind::Genus2 {
                1.0 - z.abs()
            } else {
                1.0 + z.abs()
            };
            max_steps_err = max_steps_err.max((back - z).abs() / scale);
        }
        assert!(
            max_steps_err < 1e-8,
            "{kind}: deck element maps back with error {max_steps_err:e}"
        );
    }
}

/// RP²: crossing the rim flips parity, keeps the §7.2 heading rule `2 arg a − θ`, and reduction
/// commutes with the sphere: the reduced pose is the sphere pose or J·(sphere pose).
#[test]
fn elliptic_crossing_parity_and_heading() {
    let s = SurfaceKind::Elliptic.surface();
    let k = s.kappa;
    let mut rng = Rng(11);
    for _ in 0..2000 {
        let a = Complex::from_polar(1.0 + 2.0 * rng.unit(), TAU * rng.unit());
        let theta = TAU * rng.unit() - PI;
        let p = Isometry::from_pose(k, a, theta, Parity::Even);
        let r = s.reduce_pose(p);
        assert_eq!(r.value.parity, Parity::Odd);
        assert_eq!(r.deck.parity, Parity::Odd);
        let (a2, t2, _) = r.value.to_pose();
        support::close_c(a2, -a.conj().recip(), 1e-13, "position −1/ā");
        close(
            wrap(t2 - (2.0 * a.arg() - theta)),
            0.0,
            1e-12,
            "heading 2 arg a − θ",
        );
        // The image point is the same point of the sphere quotient: d(J·P(0), P(0)) = π … i.e.
        // the antipode, and applying J again returns the original pose.
        let again = s.sides[0].pairing.compose(k, r.value);
        support::close_c(again.position(), a, 1e-12, "J∘J = id");
    }
}

/// Ghosts cover a body that crosses a side: every point of the body's disk that lies in D is
/// within r of the body itself or of one of its ghosts (all distances in the chart).
#[test]
fn ghosts_cover_crossing_bodies() {
    let mut rng = Rng(13);
    let mut out = Vec::new();
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        let r = 0.15;
        let mut crossing = 0;
        for _ in 0..400 {
            // A body near the boundary: reduce a point just inside the circumradius.
            let dir = TAU * rng.unit();
            let d = s.inradius + (s.circumradius - s.inradius) * rng.unit();
            let c0 = Complex::from_polar(k.chart_radius(d), dir);
            let Ok(red) = s.try_reduce_pose(Isometry::from_pose(k, c0, 0.0, Parity::Even)) else {
                continue;
            };
            let body = red.value;
            let centre = body.position();
            out.clear();
            s.ghosts(body, r, &mut out);
            if !out.is_empty() {
                crossing += 1;
            }
            // Sample the body's circle of radius 0.9r: each sample point, reduced into D, must be
            // covered by the body or a ghost.
            for i in 0..16 {
                let phi = TAU * f64::from(i) / 16.0;
                let q = body.apply(k, Complex::from_polar(k.chart_radius(0.9 * r), phi));
                let q_red = s.try_reduce_point(q).expect("reduces").value;
                let covered = core::iter::once(body)
                    .chain(out.iter().copied())
                    .any(|g| k.distance(g.position(), q_red) <= r + 1e-9);
                assert!(
                    covered,
                    "{kind}: sample {q_red:?} of body at {centre:?} not covered"
                );
            }
        }
        assert!(
            crossing > 50,
            "{kind}: only {crossing} crossing bodies sampled"
        );
    }
}

#[test]
fn surface_distance_properties() {
    let mut rng = Rng(17);
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        for _ in 0..2000 {
            let a = rng.reduced_point(s);
            let b = rng.reduced_point(s);
            let d = s.distance_reduced(a, b);
            close(d, s.distance_reduced(b, a), 1e-12, "symmetric");
            assert!(d <= k.distance(a, b) + 1e-12, "≤ chart distance");
            assert!(d <= s.circumradius * 2.0 + 1e-9, "≤ diameter bound");
            // Invariant under deck maps of either point.
            for g in &s.neighbours {
                let moved = g.apply(k, b);
                let red = s.try_reduce_point(moved).expect("reduces").value;
                close(s.distance_reduced(a, red), d, 1e-9, "deck invariance");
            }
        }
    }
    // RP²: d = min(d, π − d) with the antipode.
    let e = SurfaceKind::Elliptic.surface();
    close(
        e.distance_reduced(c(0.999, 0.0), c(-0.999, 0.0)),
        PI - 4.0 * libm::atan(0.999),
        1e-12,
        "across the rim",
    );
}

/// `in_frame_nearest`: seen from any pose, the nearest image of a point lies at the surface
/// distance from the pose's origin, and turning the pose turns the bearing the other way.
#[test]
fn nearest_image_in_a_frame() {
    let mut rng = Rng(29);
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        for _ in 0..2000 {
            let a = rng.reduced_point(s);
            let b = rng.reduced_point(s);
            let theta = TAU * rng.unit() - PI;
            let parity = if rng.unit() < 0.5 {
                Parity::Even
            } else {
                Parity::Odd
            };
            let frame = Isometry::from_pose(k, a, theta, parity);
            let w = s.in_frame_nearest(frame, b);
            close(
                k.distance(Complex::ZERO, w),
                s.distance_reduced(a, b),
                1e-9,
                "distance",
            );
            if parity == Parity::Even && k.distance(Complex::ZERO, w) > 1e-6 {
                let turned = Isometry::from_pose(k, a, theta + 0.25, parity);
                let w2 = s.in_frame_nearest(turned, b);
                let turn = (w2.arg() - w.arg() + 0.25 + PI).rem_euclid(TAU) - PI;
                // Ties between two images at the same distance may pick either: skip them.
                if (w2.abs() - w.abs()).abs() < 1e-12 {
                    close(turn, 0.0, 1e-9, "bearing turns by −0.25");
                }
            }
        }
    }
}

#[test]
fn scaled_surfaces() {
    for kv in [0.37, 2.5] {
        let s = Surface::with_kappa(SurfaceKind::Elliptic, Kappa::new(kv)).expect("κ > 0");
        close_rel(
            s.kappa.value() * s.area,
            TAU * f64::from(s.chi),
            1e-14,
            "Gauss–Bonnet",
        );
        let rim = 1.0 / kv.sqrt();
        let p = Isometry::from_pose(s.kappa, c(1.01 * rim, 0.0), 0.0, Parity::Even);
        let r = s.reduce_pose(p);
        support::close_c(
            r.value.position(),
            c(-rim / 1.01, 0.0),
            1e-13,
            "antipodal re-entry",
        );
    }
    for kv in [-0.37, -2.5] {
        let s = Surface::with_kappa(SurfaceKind::Genus2, Kappa::new(kv)).expect("κ < 0");
        assert_eq!(s.neighbours.len(), 48);
        close_rel(
            s.kappa.value() * s.area,
            TAU * f64::from(s.chi),
            1e-14,
            "Gauss–Bonnet",
        );
        let z = c(0.9, 0.3).scale(1.0 / (-kv).sqrt());
        let r = s.try_reduce_point(z).expect("reduces");
        support::close_c(
            r.value,
            c(0.158776069481374, 0.476328208444111).scale(1.0 / (-kv).sqrt()),
            1e-12,
            "scaled golden",
        );
    }
    assert!(Surface::with_kappa(SurfaceKind::Torus, Kappa::new(1.0)).is_none());
    assert!(Surface::with_kappa(SurfaceKind::Genus2, Kappa::new(1.0)).is_none());
}
