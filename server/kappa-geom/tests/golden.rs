//! The golden values of GEOMETRY.md §9 (float formulas against 40-digit mpmath), ≤ 1e-13 relative.

mod support;

use kappa_geom::construct::{geodesic_circle, midpoint_from_origin};
use kappa_geom::{Isometry, Kappa, Parity, SurfaceKind, Twist, c, log};
use support::{close_c, close_rel};

const TOL: f64 = 1e-13;

#[test]
fn distance() {
    for (k, want) in [
        (-1.0, 1.17715314696803),
        (0.0, 1.0),
        (1.0, 0.864754319393041),
    ] {
        let d = Kappa::new(k).distance(c(0.3, 0.2), c(-0.1, 0.5));
        close_rel(d, want, TOL, &format!("d at κ={k}"));
    }
}

#[test]
fn compose() {
    let cases = [
        (
            -1.0,
            c(-0.241315001359735, 0.352998343914904),
            -0.886495316578209,
        ),
        (0.0, c(-0.255044984008793, 0.307205363174888), -0.7),
        (
            1.0,
            c(-0.259897534644786, 0.26591749245396),
            -0.537884701087277,
        ),
    ];
    for (k, a, theta) in cases {
        let k = Kappa::new(k);
        let p1 = Isometry::from_pose(k, c(0.2, 0.1), 0.5, Parity::Even);
        let p2 = Isometry::from_pose(k, c(-0.3, 0.4), -1.2, Parity::Even);
        let (ga, gt, gp) = p1.compose(k, p2).to_pose();
        close_rel(ga.re, a.re, TOL, "a.re");
        close_rel(ga.im, a.im, TOL, "a.im");
        close_rel(gt, theta, TOL, "theta");
        assert_eq!(gp, Parity::Even);
    }
}

#[test]
fn exp_and_log() {
    let cases = [
        (
            -1.0,
            c(1.68677420732793, 0.853905421307863),
            c(1.58582435385746, 0.243972977516532),
        ),
        (
            0.0,
            c(0.764842187284488, 0.644217687237691),
            c(1.19640427629857, 0.184062196353626),
        ),
        (
            1.0,
            c(0.0807418963615767, 0.468275331741091),
            c(0.86965418751917, 0.133792951926026),
        ),
    ];
    for (k, alpha, beta) in cases {
        let k = Kappa::new(k);
        let g = Twist::new(0.7, c(1.3, 0.2)).exp(k, 2.0);
        close_c(g.alpha, alpha, TOL, "alpha");
        close_c(g.beta, beta, TOL, "beta");
        let xi = log(k, g);
        close_rel(xi.omega, 1.4, TOL, "log ω");
        close_c(xi.v, c(2.6, 0.4), TOL, "log v");
    }
}

#[test]
fn circle() {
    let cases = [
        (
            -1.0,
            c(0.379879754084861, 0.0949699385212153),
            0.205376814874706,
        ),
        (
            1.0,
            c(0.430855362670976, 0.107713840667744),
            0.302098481551973,
        ),
    ];
    for (k, centre, radius) in cases {
        let circle = geodesic_circle(Kappa::new(k), c(0.4, 0.1), 0.5).expect("a circle");
        close_c(circle.centre, centre, TOL, "centre");
        close_rel(circle.radius, radius, TOL, "radius");
        assert!(!circle.exterior);
    }
}

#[test]
fn midpoint() {
    for (k, m) in [(-1.0, 0.292893218813452), (1.0, 0.224744871391589)] {
        let got = midpoint_from_origin(Kappa::new(k), c(0.5, 0.5));
        close_c(got, c(m, m), TOL, "midpoint");
    }
}

#[test]
fn octagon_reduction_golden() {
    let s = SurfaceKind::Genus2.surface();
    let r = s.try_reduce_point(c(0.9, 0.3)).expect("reduces");
    close_c(
        r.value,
        c(0.158776069481374, 0.476328208444111),
        TOL,
        "reduced",
    );
    assert_eq!(r.deck.parity, Parity::Even);
    // The recorded deck element is g₆⁻¹g₃⁻¹g₀⁻¹ (j = 0, 3, 6 in turn).
    let g = |j: usize| s.sides[j].pairing_inv;
    let k = s.kappa;
    let want = g(6).compose(k, g(3).compose(k, g(0)));
    close_c(r.deck.position(), want.position(), 1e-12, "deck word");
}

#[test]
fn elliptic_rim_crossing_golden() {
    // §7.2: pose (1.02, θ=0) becomes (−0.980392…, 0, ε=1).
    let s = SurfaceKind::Elliptic.surface();
    let p = Isometry::from_pose(s.kappa, c(1.02, 0.0), 0.0, Parity::Even);
    let (a, theta, parity) = s.reduce_pose(p).value.to_pose();
    close_c(a, c(-1.0 / 1.02, 0.0), TOL, "position");
    assert!(theta.abs() < TOL, "heading {theta}");
    assert_eq!(parity, Parity::Odd);
}
