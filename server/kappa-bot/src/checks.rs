//! What a watching player would notice as a glitch: an entity that jumps. A reference is the
//! promise "this is where the entity will be" (SPEC §6.3); the server re-issues it only when
//! the truth leaves the prediction by more than `REF_TOLERANCE` (1e-3), or at an event (a
//! button change, a collision). So the old reference predicted to the new one's anchor must land
//! close to the new one: farther than a bound is a jump (a teleport on screen).

use kappa_net::{Predictor, RefBody, Table};

/// Default bound of a jump, metric units (20 m: 20 × `REF_TOLERANCE`, and well above what a
/// button change costs over a snapshot interval — thrust 1.2 units/s² over 2 ticks moves a ship
/// less than 1e-3).
pub const DEFAULT_JUMP_BOUND: f64 = 0.02;
/// Tables further apart than this many snapshot intervals are not compared (after a dropped run
/// of snapshots the old prediction legitimately drifts with every button change in between).
pub const MAX_COMPARED_INTERVALS: u64 = 4;

/// One jump: the entity, the tick of the new reference, and the distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jump {
    /// Entity id.
    pub id: u32,
    /// The new table's tick.
    pub tick: u64,
    /// Distance between the old reference's prediction and the new reference, units.
    pub distance: f64,
}

/// Compares consecutive tables.
#[derive(Clone, Copy, Debug)]
pub struct JumpCheck {
    /// A distance above this is a jump, metric units.
    pub bound: f64,
    /// The largest distance seen (jump or not), units.
    pub max_seen: f64,
    /// References compared.
    pub compared: u64,
}

impl JumpCheck {
    /// With a bound in metric units.
    #[must_use]
    pub const fn new(bound: f64) -> Self {
        Self {
            bound,
            max_seen: 0.0,
            compared: 0,
        }
    }

    /// Compare every entity present in both `old` and `new` whose reference changed; push the
    /// jumps to `out`.
    pub fn compare(&mut self, p: &Predictor, old: &Table, new: &Table, out: &mut Vec<Jump>) {
        if new.tick <= old.tick || new.tick - old.tick > MAX_COMPARED_INTERVALS * p.interval() {
            return;
        }
        for (&id, r1) in &new.entities {
            let Some(r0) = old.entities.get(&id) else {
                continue;
            };
            if r0 == r1 || r1.anchor < r0.anchor {
                continue;
            }
            let same_kind = matches!(
                (r0.body, r1.body),
                (RefBody::Ship { .. }, RefBody::Ship { .. })
                    | (RefBody::Rock { .. }, RefBody::Rock { .. })
                    | (RefBody::Bullet { .. }, RefBody::Bullet { .. })
            );
            let predicted = p.predict(r0, r1.anchor).pose.position();
            let actual = p.pose(r1.pose).position();
            let d = if same_kind {
                p.surface().distance_reduced(predicted, actual)
            } else {
                f64::INFINITY
            };
            self.compared += 1;
            if d.is_finite() {
                self.max_seen = self.max_seen.max(d);
            }
            if !(d <= self.bound) {
                out.push(Jump {
                    id,
                    tick: new.tick,
                    distance: d,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kappa_geom::{Complex, Isometry, Parity, SurfaceKind};
    use kappa_net::Reference;
    use kappa_proto::snapshot::RockSize;

    fn rock(p: &Predictor, anchor: u64, x: f64, speed: u16) -> Reference {
        let k = p.surface().kappa;
        Reference {
            anchor,
            pose: p.quantize(Isometry::from_pose(k, Complex::real(x), 0.0, Parity::Even)),
            body: RefBody::Rock {
                size: RockSize::Small,
                speed,
            },
        }
    }

    #[test]
    fn a_consistent_reissue_is_no_jump_and_a_teleport_is() {
        for kind in SurfaceKind::ALL {
            let p = Predictor::new(kind, 2);
            let mut old = Table {
                tick: 10,
                ..Table::default()
            };
            // A rock at 0.25 units/s along +x, anchored at tick 10.
            old.entities.insert(7, rock(&p, 10, 0.0, 512));
            // Re-issued at tick 12 where its old reference predicts it.
            let moved = p.predict_quantized(&old.entities[&7], 12);
            let mut new = Table {
                tick: 12,
                ..Table::default()
            };
            new.entities.insert(7, moved);
            let mut check = JumpCheck::new(DEFAULT_JUMP_BOUND);
            let mut jumps = Vec::new();
            check.compare(&p, &old, &new, &mut jumps);
            assert!(jumps.is_empty(), "{kind}: {jumps:?}");
            assert_eq!(check.compared, 1);
            // The same entity 0.1 units away: a jump.
            new.entities.insert(7, rock(&p, 12, 0.1, 512));
            check.compare(&p, &old, &new, &mut jumps);
            assert_eq!(jumps.len(), 1, "{kind}");
            assert!(jumps[0].distance > 0.09, "{kind}: {jumps:?}");
        }
    }
}
