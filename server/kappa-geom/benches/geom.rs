//! ns per operation of the kernel's hot paths.
//!
//! Run with `make bench-geom` (= `cargo bench -p kappa-geom --bench geom`); criterion prints the
//! time per operation of each line.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kappa_geom::{Isometry, Kappa, Parity, SurfaceKind, Twist, c, log};

fn kernel(cr: &mut Criterion) {
    for (name, kv) in [("k=-1", -1.0), ("k=0", 0.0), ("k=+1", 1.0)] {
        let k = Kappa::new(kv);
        let p = Isometry::from_pose(k, c(0.2, 0.1), 0.5, Parity::Even);
        let q = Isometry::from_pose(k, c(-0.3, 0.4), -1.2, Parity::Odd);
        let z = c(0.3, -0.2);
        let xi = Twist::new(0.7, c(1.3, 0.2));
        let g = xi.exp(k, 0.5);
        let mut group = cr.benchmark_group(name);
        group.bench_function("compose", |b| {
            b.iter(|| black_box(p).compose(k, black_box(q)))
        });
        group.bench_function("apply", |b| b.iter(|| black_box(q).apply(k, black_box(z))));
        group.bench_function("distance", |b| {
            b.iter(|| k.distance(black_box(z), black_box(c(-0.1, 0.5))))
        });
        group.bench_function("exp", |b| {
            b.iter(|| black_box(xi).exp(k, black_box(1.0 / 60.0)))
        });
        group.bench_function("log", |b| b.iter(|| log(k, black_box(g))));
        group.finish();
    }
}

fn surfaces(cr: &mut Criterion) {
    for kind in SurfaceKind::ALL {
        let s = kind.surface();
        let k = s.kappa;
        // A pose just across a side (one reduction step, the common case in a tick) and one
        // inside D (the test alone).
        let edge = k.chart_radius(s.inradius); // chart distance of the nearest side (on the x-axis)
        let outside = Isometry::from_pose(k, c(edge * 1.02, 0.05), 0.3, Parity::Even);
        let inside = Isometry::from_pose(k, c(0.1, 0.05), 0.3, Parity::Even);
        let a = c(0.3, 0.1).scale(s.chart_circumradius);
        let b = c(-0.5, 0.4).scale(s.chart_circumradius);
        let mut group = cr.benchmark_group(kind.as_str());
        group.bench_function("reduce pose (across a side)", |bch| {
            bch.iter(|| s.try_reduce_pose(black_box(outside)))
        });
        group.bench_function("reduce pose (inside)", |bch| {
            bch.iter(|| s.try_reduce_pose(black_box(inside)))
        });
        group.bench_function("reduce point (across a side)", |bch| {
            bch.iter(|| s.try_reduce_point(black_box(outside.position())))
        });
        group.bench_function("surface distance", |bch| {
            bch.iter(|| s.distance_reduced(black_box(a), black_box(b)))
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = kernel, surfaces
}
criterion_main!(benches);
