//! A real match published and received: every assembled table equals the published one, and
//! every reference predicts the true state within the tolerances.

mod common;

use kappa_geom::SurfaceKind;
use kappa_net::{Assembler, Publisher};
use kappa_proto::msg::ServerMsg;
use kappa_sim::scenario::{bot_match, step_bots};

const INTERVAL: u64 = 2;

fn play(kind: SurfaceKind, seconds: u64, ack_lag: usize) -> (u64, u64, usize) {
    let (mut world, mut bots) = bot_match(kind, 7);
    let mut publisher = Publisher::new(kind, INTERVAL);
    let mut receiver = Assembler::new(kind, INTERVAL);
    let mut acked: Vec<u64> = Vec::new();
    let (mut key_bytes, mut delta_bytes, mut deltas) = (0u64, 0u64, 0usize);
    for _ in 0..seconds * 60 {
        let buttons = step_bots(&mut world, &mut bots);
        let tick = world.tick();
        if !tick.is_multiple_of(INTERVAL) {
            continue;
        }
        let table = publisher.publish(tick, &world, &buttons);
        // Every reference predicts the truth at T within the tolerances.
        common::assert_references_predict(kind, &publisher, &table, &world, tick);
        let baseline = if acked.len() > ack_lag {
            Some(acked[acked.len() - 1 - ack_lag])
        } else {
            acked.last().copied()
        };
        let parts = publisher.encode(baseline, None, 0).expect("encodes");
        let mut got = None;
        for bytes in &parts {
            assert!(bytes.len() <= 1200, "part of {} bytes", bytes.len());
            if baseline.is_some() {
                delta_bytes += bytes.len() as u64
            } else {
                key_bytes += bytes.len() as u64
            }
            let Ok(ServerMsg::Snapshot(snap)) = ServerMsg::decode(bytes) else {
                panic!("a snapshot")
            };
            got = receiver.push(&snap).expect("applies");
        }
        if baseline.is_some() {
            deltas += 1
        }
        let got = got.expect("the last part completes the table");
        assert_eq!(
            *got, *table,
            "{kind}: assembled table differs at tick {tick}"
        );
        acked.push(tick);
    }
    (key_bytes, delta_bytes, deltas)
}

#[test]
fn tables_roundtrip_on_every_surface() {
    for kind in SurfaceKind::ALL {
        let (key, delta, n) = play(kind, 20, 3);
        assert!(key > 0 && n > 500);
        let per = delta as f64 / n as f64;
        eprintln!("{kind}: keyframe {key} B, deltas {per:.1} B on average over {n}");
        // A standard-size match of 8 bots: deltas stay far below the 1200-byte part.
        assert!(per < 400.0, "{kind}: {per} bytes per delta");
    }
}
