//! Prediction (SPEC §6.3): a [`Predictor`] dequantizes a [`Reference`] and moves it on to any
//! later tick — rocks and bullets by the exact geodesic flow, ships by the game's own ship
//! integrator with the reference's buttons held — and quantizes the result as the base of a
//! residual record. The TypeScript mirror is `client/src/net/predict.ts`.

use kappa_geom::{Complex, Isometry, Surface, SurfaceKind, Twist};
use kappa_proto::quant::dequantize_speed;
use kappa_sim::Buttons;
use kappa_sim::config::{SHIP_MAX_SPEED, SHIP_THRUST, SHIP_TURN_RATE, TICK};
use kappa_sim::integrate::{TurnStep, ship_step};

use crate::quant::{self, dequantize_ship_velocity, quantize_ship_velocity};
use crate::table::{QPose, RefBody, Reference};

/// A predicted float state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Predicted {
    /// Pose, reduced into the domain.
    pub pose: Isometry,
    /// Body velocity (ships: `u`; rocks and bullets: `(speed, 0)`).
    pub velocity: Complex,
}

/// Dequantization and prediction for one match (SPEC §6.3).
#[derive(Clone, Debug)]
pub struct Predictor {
    surface: &'static Surface,
    rho: f64,
    /// Ticks per snapshot interval.
    interval: u64,
    turns: [TurnStep; 3],
}

impl Predictor {
    /// For a match on `surface` sending a snapshot every `interval` ticks.
    ///
    /// # Panics
    /// If `interval` is 0.
    #[must_use]
    pub fn new(surface: SurfaceKind, interval: u64) -> Self {
        assert!(interval > 0, "snapshot interval must be at least one tick");
        let turn = |s: f64| TurnStep::new(s * SHIP_TURN_RATE, TICK);
        Self {
            surface: surface.surface(),
            rho: quant::rho(surface),
            interval,
            turns: [turn(-1.0), turn(0.0), turn(1.0)],
        }
    }

    /// The surface.
    #[must_use]
    pub fn surface(&self) -> &'static Surface {
        self.surface
    }

    /// Ticks per snapshot interval.
    #[must_use]
    pub fn interval(&self) -> u64 {
        self.interval
    }

    /// The isometry of a quantized pose (renormalised, reduced).
    #[must_use]
    pub fn pose(&self, q: QPose) -> Isometry {
        quant::pose_isometry(self.surface, q)
    }

    /// Quantize a pose (in the domain).
    #[must_use]
    pub fn quantize(&self, pose: Isometry) -> QPose {
        quant::quantize_pose(pose, self.rho)
    }

    fn reduce(&self, pose: Isometry) -> Isometry {
        self.surface.try_reduce_pose(pose).map_or(pose, |r| r.value)
    }

    /// The state predicted from `r` at `tick` (≥ the anchor; ships step whole ticks).
    #[must_use]
    pub fn predict(&self, r: &Reference, tick: u64) -> Predicted {
        let start = self.pose(r.pose);
        match r.body {
            RefBody::Ship { ux, uy, .. } => {
                let at_anchor = Predicted {
                    pose: start,
                    velocity: dequantize_ship_velocity(ux, uy),
                };
                self.advance_ship(r, at_anchor, tick.saturating_sub(r.anchor))
            }
            RefBody::Rock { speed, .. } | RefBody::Bullet { speed, .. } => {
                // Ticks as f64: exact for any tick count a match reaches.
                let n = tick.saturating_sub(r.anchor);
                self.predict_body(start, dequantize_speed(speed), n as f64)
            }
        }
    }

    /// `n` more ticks of a ship predicted from `r` (its buttons held) from the state `from`.
    /// Stepping a cached state on gives exactly the bits of predicting from the anchor: the
    /// same operations in the same order.
    #[must_use]
    pub fn advance_ship(&self, r: &Reference, from: Predicted, n: u64) -> Predicted {
        let k = self.surface.kappa;
        let buttons = match r.body {
            RefBody::Ship { buttons, .. } => Buttons::from_bits_truncate(buttons),
            _ => Buttons::NONE,
        };
        let turn = self.turns[usize::from((buttons.turn() + 1).unsigned_abs())];
        let thrust = if buttons.contains(Buttons::THRUST) {
            SHIP_THRUST
        } else {
            0.0
        };
        let mut pose = from.pose;
        let mut u = from.velocity;
        for _ in 0..n {
            let (p, v) = ship_step(k, pose, u, turn, thrust, SHIP_MAX_SPEED, TICK);
            pose = self.reduce(p);
            u = v;
        }
        Predicted { pose, velocity: u }
    }

    /// A rock or bullet at `pose` moving at `speed` along its heading, `ticks` later (any real
    /// number of ticks: the client draws between them).
    #[must_use]
    pub fn predict_body(&self, pose: Isometry, speed: f64, ticks: f64) -> Predicted {
        let k = self.surface.kappa;
        let step = Twist::new(0.0, Complex::real(speed)).exp(k, ticks * TICK);
        Predicted {
            pose: self.reduce(pose.compose(k, step)),
            velocity: Complex::real(speed),
        }
    }

    /// The quantized prediction of `r` at `tick` (the base of a residual record).
    #[must_use]
    pub fn predict_quantized(&self, r: &Reference, tick: u64) -> Reference {
        let p = self.predict(r, tick);
        let body = match r.body {
            RefBody::Ship {
                slot,
                flags,
                buttons,
                ..
            } => {
                let (ux, uy) = quantize_ship_velocity(p.velocity);
                RefBody::Ship {
                    slot,
                    flags,
                    buttons,
                    ux,
                    uy,
                }
            }
            other => other,
        };
        Reference {
            anchor: tick,
            pose: self.quantize(p.pose),
            body,
        }
    }

    /// Snapshot intervals from `anchor` to `tick`.
    pub(crate) fn age(&self, anchor: u64, tick: u64) -> u32 {
        u32::try_from((tick.saturating_sub(anchor)) / self.interval).unwrap_or(u32::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stepping a cached ship prediction on gives the same bits as predicting from the anchor.
    #[test]
    fn advancing_a_cached_prediction_is_exact() {
        for kind in SurfaceKind::ALL {
            let p = Predictor::new(kind, 2);
            for buttons in 0..16u8 {
                let r = Reference {
                    anchor: 100,
                    pose: QPose {
                        qx: 40_000,
                        qy: -70_000,
                        h: 1234,
                        parity: buttons & 1,
                    },
                    body: RefBody::Ship {
                        slot: 0,
                        flags: 0,
                        buttons,
                        ux: 900,
                        uy: -300,
                    },
                };
                let mut cached = p.predict(&r, 100);
                for t in (102..=340).step_by(2) {
                    cached = p.advance_ship(&r, cached, 2);
                    assert_eq!(
                        cached,
                        p.predict(&r, t),
                        "{kind} buttons {buttons} tick {t}"
                    );
                }
            }
        }
    }
}
