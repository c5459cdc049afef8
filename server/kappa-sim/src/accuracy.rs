//! The integrator accuracy study of GEOMETRY.md §6.5, with this crate's integrators: a free body
//! at unit speed from `q₀ = 0.3+0.2i`, heading 1 rad, reduced on the closed surface after every
//! step, for κ ∈ {−1, 0, +1} (octagon, torus, RP²) and h ∈ {1/30, 1/60, 1/120}. Reported: the
//! energy behaviour over the run and the surface distance to the exact flow at 2 s and at the
//! end.

use core::fmt::Write as _;

use kappa_geom::{Complex, Isometry, Parity, SurfaceKind, c};

use crate::integrate::{
    Integrator, chart_velocity, energy, free_step_element, momentum, rk4_step, vi1_step, vimid_step,
};

/// The steps of the published table.
pub const TABLE_STEPS: u64 = 100_000;
/// The time steps of the table, s.
pub const TABLE_STEPS_H: [f64; 3] = [1.0 / 30.0, 1.0 / 60.0, 1.0 / 120.0];
/// The surfaces of the table, by κ: −1, 0, +1.
pub const TABLE_SURFACES: [SurfaceKind; 3] = [
    SurfaceKind::Genus2,
    SurfaceKind::Torus,
    SurfaceKind::Elliptic,
];
/// A run whose energy leaves `E₀·(1 ± BLOW_UP)` counts as blown up and is stopped.
pub const BLOW_UP: f64 = 0.5;

/// How the energy behaved over a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnergyVerdict {
    /// The largest deviation in the run is at most twice that of its first tenth.
    Bounded,
    /// It keeps growing.
    Drifts,
    /// `|E/E₀ − 1| > BLOW_UP` first at `step`, with `ratio = E/E₀` then.
    BlewUp {
        /// The step.
        step: u64,
        /// E/E₀ at that step.
        ratio: f64,
    },
}

/// One integrator at one (κ, h).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyRow {
    /// The surface (κ = its curvature).
    pub surface: SurfaceKind,
    /// Time step, s.
    pub h: f64,
    /// The integrator.
    pub integrator: Integrator,
    /// The largest `|E/E₀ − 1|` over the steps run.
    pub max_energy_deviation: f64,
    /// Drift verdict.
    pub verdict: EnergyVerdict,
    /// Surface distance to the exact flow at t = 2 s.
    pub error_at_2s: f64,
    /// Surface distance to the exact flow after the last step (NaN if it blew up).
    pub error_at_end: f64,
    /// Mean fixed-point iterations per step (VImid only).
    pub mean_iterations: Option<f64>,
}

/// Run one integrator for `steps` steps at time step `h` on `kind`.
#[must_use]
pub fn run(kind: SurfaceKind, h: f64, integrator: Integrator, steps: u64) -> AccuracyRow {
    let s = kind.surface();
    let k = s.kappa;
    let q0 = c(0.3, 0.2);
    let mut pose = Isometry::from_pose(k, q0, 1.0, Parity::Even);
    let v = Complex::ONE;
    let step = free_step_element(k, v, h);
    let mut q = q0;
    let mut qdot = chart_velocity(k, pose, v);
    let mut p = momentum(k, q, qdot);
    let e0 = energy(k, q, p);
    let at_2s = libm::round(2.0 / h) as u64;
    let tenth = (steps / 10).max(1);
    let (mut max_dev, mut max_dev_tenth) = (0.0_f64, 0.0_f64);
    let mut verdict = None;
    let mut error_at_2s = f64::NAN;
    let mut error_at_end = f64::NAN;
    let mut iterations = 0u64;
    for n in 1..=steps {
        pose = s.reduce_pose(pose.compose(k, step)).value;
        let e = match integrator {
            Integrator::Exact => {
                q = pose.position();
                e0 // the body speed is kept bit for bit: |v|² = 1
            }
            Integrator::Vi1 | Integrator::ViMid => {
                let (q1, p1) = if integrator == Integrator::Vi1 {
                    vi1_step(k, q, p, h)
                } else {
                    let (q1, p1, it) = vimid_step(k, q, p, h);
                    iterations += u64::from(it);
                    (q1, p1)
                };
                let Ok(r) = s.try_reduce_point(q1) else {
                    verdict = Some(EnergyVerdict::BlewUp {
                        step: n,
                        ratio: f64::NAN,
                    });
                    break;
                };
                p = r.deck.push_momentum(k, q1, p1);
                q = r.value;
                energy(k, q, p)
            }
            Integrator::Rk4 => {
                let (q1, v1) = rk4_step(k, q, qdot, h);
                let Ok(r) = s.try_reduce_point(q1) else {
                    verdict = Some(EnergyVerdict::BlewUp {
                        step: n,
                        ratio: f64::NAN,
                    });
                    break;
                };
                qdot = r.deck.push_velocity(k, q1, v1);
                q = r.value;
                let l = k.lambda(q);
                l * l * qdot.norm_sqr()
            }
        };
        let dev = (e / e0 - 1.0).abs();
        max_dev = max_dev.max(dev);
        if n <= tenth {
            max_dev_tenth = max_dev;
        }
        if n == at_2s {
            error_at_2s = s.distance_reduced(q, pose.position());
        }
        if !(dev <= BLOW_UP) {
            verdict = Some(EnergyVerdict::BlewUp {
                step: n,
                ratio: e / e0,
            });
            break;
        }
        if n == steps {
            error_at_end = s.distance_reduced(q, pose.position());
        }
    }
    let verdict = verdict.unwrap_or(if max_dev > 2.0 * max_dev_tenth && max_dev > 1e-13 {
        EnergyVerdict::Drifts
    } else {
        EnergyVerdict::Bounded
    });
    AccuracyRow {
        surface: kind,
        h,
        integrator,
        max_energy_deviation: max_dev,
        verdict,
        error_at_2s,
        error_at_end,
        mean_iterations: (integrator == Integrator::ViMid)
            .then(|| iterations as f64 / steps as f64),
    }
}

/// The whole table: every surface × h × integrator, `steps` steps each.
#[must_use]
pub fn table(steps: u64) -> Vec<AccuracyRow> {
    let mut rows = Vec::new();
    for kind in TABLE_SURFACES {
        for h in TABLE_STEPS_H {
            for integ in [
                Integrator::Vi1,
                Integrator::ViMid,
                Integrator::Rk4,
                Integrator::Exact,
            ] {
                rows.push(run(kind, h, integ, steps));
            }
        }
    }
    rows
}

fn energy_cell(r: &AccuracyRow) -> String {
    match r.verdict {
        EnergyVerdict::BlewUp { step, ratio } => format!("E/E0={ratio:.2}@{step}"),
        EnergyVerdict::Bounded if r.max_energy_deviation == 0.0 => "0".to_owned(),
        EnergyVerdict::Bounded => format!("{:.1e} ok", r.max_energy_deviation),
        EnergyVerdict::Drifts => format!("{:.1e} DR", r.max_energy_deviation),
    }
}

fn err(x: f64) -> String {
    if x.is_nan() {
        "—".to_owned()
    } else if x == 0.0 {
        "0".to_owned()
    } else {
        format!("{x:.1e}")
    }
}

/// The table in the layout of GEOMETRY.md §6.5 (rows in the order of [`table`]), plus the
/// error after the last step.
#[must_use]
pub fn format_table(rows: &[AccuracyRow], steps: u64) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "energy: max |E/E0-1| over {steps} steps (ok = bounded, DR = drifts, E/E0=x@n = left \
         E0·(1±{BLOW_UP}) at step n); errors = surface distance to the exact flow"
    );
    let _ = writeln!(
        out,
        "| κ | h | VI1 | VImid | RK4 | exact | err @2 s: VI1 / VImid / RK4 / exact | err @{steps} steps: VI1 / VImid / RK4 | VImid iters |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
    for chunk in rows.chunks(4) {
        let [vi1, mid, rk4, exact] = chunk else {
            continue;
        };
        let _ = writeln!(
            out,
            "| {:+} | 1/{} | {} | {} | {} | {} | {} / {} / {} / {} | {} / {} / {} | {:.1} |",
            vi1.surface.kappa().value(),
            libm::round(1.0 / vi1.h),
            energy_cell(vi1),
            energy_cell(mid),
            energy_cell(rk4),
            energy_cell(exact),
            err(vi1.error_at_2s),
            err(mid.error_at_2s),
            err(rk4.error_at_2s),
            err(exact.error_at_2s),
            err(vi1.error_at_end),
            err(mid.error_at_end),
            err(rk4.error_at_end),
            mid.mean_iterations.unwrap_or(f64::NAN),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A short run shows the orders of §6.5: at 2 s VI1 ≫ VImid ≫ RK4 ≫ exact, and VI1's error
    /// halves when h halves (order 1) while VImid's quarters (order 2).
    #[test]
    fn orders_at_two_seconds() {
        for kind in [SurfaceKind::Genus2, SurfaceKind::Elliptic] {
            let err = |h, i| run(kind, h, i, libm::round(2.0 / h) as u64).error_at_2s;
            let (h1, h2) = (1.0 / 30.0, 1.0 / 60.0);
            let (v1, v2) = (err(h1, Integrator::Vi1), err(h2, Integrator::Vi1));
            let (m1, m2) = (err(h1, Integrator::ViMid), err(h2, Integrator::ViMid));
            let r = err(h2, Integrator::Rk4);
            assert!(v2 > m2 && m2 > r && r > 0.0, "{kind}: {v2:e} {m2:e} {r:e}");
            assert!(
                (1.8..2.2).contains(&(v1 / v2)),
                "{kind}: VI1 ratio {}",
                v1 / v2
            );
            assert!(
                (3.6..4.4).contains(&(m1 / m2)),
                "{kind}: VImid ratio {}",
                m1 / m2
            );
            assert_eq!(err(h2, Integrator::Exact), 0.0);
        }
    }

    /// The paper's RP² blow-up step of VI1 at h = 1/30 (table: E=1.5@478) is reproduced.
    #[test]
    fn vi1_blows_up_on_rp2_as_published() {
        let row = run(SurfaceKind::Elliptic, 1.0 / 30.0, Integrator::Vi1, 1000);
        assert!(
            matches!(row.verdict, EnergyVerdict::BlewUp { step: 478, ratio } if ratio > 1.5),
            "{:?}",
            row.verdict
        );
    }
}
