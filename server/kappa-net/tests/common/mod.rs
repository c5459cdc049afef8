//! What the integration tests share: the check that every published reference predicts the
//! true state.

use kappa_geom::SurfaceKind;
use kappa_net::{Publisher, REF_TOLERANCE_FOR_TESTS as TOL, Table};
use kappa_sim::World;

/// Every entity of `world` has a reference in `table` (published at `tick`), and it predicts
/// the entity's true position at `tick` within the tolerance.
pub(crate) fn assert_references_predict(
    kind: SurfaceKind,
    publisher: &Publisher,
    table: &Table,
    world: &World,
    tick: u64,
) {
    for e in world.entities() {
        let r = table
            .entities
            .get(&e.id.0)
            .expect("every entity has a reference");
        let p = publisher.predictor().predict(r, tick);
        let d = world
            .surface()
            .distance_reduced(p.pose.position(), e.pose.position());
        assert!(d <= TOL, "{kind}: entity {} predicted {d} off", e.id.0);
    }
}
