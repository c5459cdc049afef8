//! Building the [`Tables`] of a surface: the vertices of D, the sides that separate D from each
//! neighbour tile, the pulled-back side normals of every image, the candidate lists per side
//! mask, the radius classes and the grid size.

use kappa_geom::{Complex, DVec3, Isometry, Surface};

use super::{ClassData, MAX_NEIGHBOURS, MAX_SIDES, SLACK, SideTests, Tables, class_radius};
use crate::chart::chart_circle;
use crate::config::{BULLET_RADIUS, PROBE_MAX_RADIUS, ROCK_RADIUS, SHIP_RADIUS};

/// The vertices of D: intersections `X ∝ n_i × n_j` of two side lines that lie in D.
pub(super) fn vertices(s: &Surface) -> Vec<Complex> {
    let k = s.kappa.value();
    let mut out: Vec<Complex> = Vec::new();
    for (i, a) in s.sides.iter().enumerate() {
        for b in &s.sides[i + 1..] {
            let x = a.normal.cross(b.normal);
            let q = x.x * x.x + k * (x.y * x.y + x.z * x.z);
            if !(q > 1e-12) {
                continue; // parallel (torus) or ideal
            }
            let x = x * (x.x.signum() / q.sqrt());
            let z = kappa_geom::c(x.y, x.z).scale(1.0 / (1.0 + x.x));
            if s.side_excess(z) <= 1e-9 && !out.iter().any(|v| (*v - z).abs() < 1e-9) {
                out.push(z);
            }
        }
    }
    out
}

/// The vector m with `rows[a]·m = rhs[a]` (Cramer's rule; the rows are the model points of 0,
/// 0.3 and 0.3i, well conditioned).
fn solve3(rows: [DVec3; 3], rhs: [f64; 3]) -> DVec3 {
    let rows = rows.map(<[f64; 3]>::from);
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(rows);
    DVec3::from_array(core::array::from_fn(|col| {
        let mut m = rows;
        for (row, r) in m.iter_mut().zip(rhs) {
            row[col] = r;
        }
        det3(m) / d
    }))
}

impl Tables {
    /// Build the tables of `s`.
    pub(super) fn build(s: &Surface) -> Self {
        assert!(
            s.sides.len() <= MAX_SIDES,
            "{} sides: raise MAX_SIDES",
            s.sides.len()
        );
        assert!(
            s.neighbours.len() <= MAX_NEIGHBOURS,
            "{} neighbours: raise MAX_NEIGHBOURS",
            s.neighbours.len()
        );
        let k = s.kappa;
        let verts = vertices(s);
        // Sides whose lines separate D from g⁻¹D (all of g⁻¹D's vertices and centre beyond).
        let sep: Vec<u16> = s
            .neighbours
            .iter()
            .map(|g| {
                let gi = g.inverse();
                let mut points: Vec<DVec3> =
                    verts.iter().map(|v| k.embed(gi.apply(k, *v))).collect();
                points.push(gi.embed_position(k));
                let mut mask = 0u16;
                for (j, side) in s.sides.iter().enumerate() {
                    if points.iter().all(|x| side.normal.dot(*x) >= -1e-9) {
                        mask |= 1 << j;
                    }
                }
                mask
            })
            .collect();
        // X(g·z) = M_g X(z) is linear in X(z); solve m·X(z_a) = n·X(g z_a) on three points.
        let basis = [
            Complex::ZERO,
            kappa_geom::c(0.3, 0.0),
            kappa_geom::c(0.0, 0.3),
        ];
        let xb: Vec<DVec3> = basis.iter().map(|z| k.embed(*z)).collect();
        let mut image_normals = Vec::with_capacity(s.neighbours.len() * s.sides.len());
        let mut image_start = Vec::with_capacity(s.neighbours.len() + 1);
        for g in &s.neighbours {
            image_start.push(u16::try_from(image_normals.len()).expect("≤ 48 × 8 normals"));
            // gD's vertices: n·X has the sign of a linear function on the Klein polygon, so
            // they decide on which side of a line the whole tile lies (RP²'s disk has none:
            // keep its side).
            let tile: Vec<DVec3> = verts.iter().map(|v| k.embed(g.apply(k, *v))).collect();
            for side in &s.sides {
                if !tile.is_empty() && tile.iter().all(|x| side.normal.dot(*x) <= 1e-9) {
                    continue;
                }
                let rhs: [f64; 3] = core::array::from_fn(|a| {
                    // Through the pose g·M_z: fine where g(z) = ∞ (RP²'s J(0)).
                    let image = g.compose(k, Isometry::translation_to(k, basis[a]));
                    side.normal.dot(image.embed_position(k))
                });
                image_normals.push(solve3([xb[0], xb[1], xb[2]], rhs));
            }
        }
        image_start.push(u16::try_from(image_normals.len()).expect("≤ 48 × 8 normals"));
        let masks = 1usize << s.sides.len();
        let mut cand_start = Vec::with_capacity(masks + 1);
        let mut cand = Vec::new();
        for m in 0..masks {
            cand_start.push(u16::try_from(cand.len()).expect("≤ 256 masks × 48 neighbours"));
            for (i, sm) in sep.iter().enumerate() {
                if usize::from(*sm) & !m == 0 {
                    cand.push(u8::try_from(i).expect("at most 48 neighbours"));
                }
            }
        }
        cand_start.push(u16::try_from(cand.len()).expect("≤ 256 masks × 48 neighbours"));

        let classes = core::array::from_fn(|cl| {
            let r = class_radius(cl);
            let reach = r + PROBE_MAX_RADIUS;
            ClassData {
                near_threshold: -k.sin(reach) * (1.0 + SLACK) - 1e-12,
                far_threshold: k.sin(reach) * (1.0 + SLACK) + 1e-12,
                p_ship: k.chart_radius(reach) * (1.0 + SLACK),
                p_bullet: k.chart_radius(r + BULLET_RADIUS) * (1.0 + SLACK),
            }
        });
        let grid_half = s.chart_box_half * (1.0 + SLACK)
            // A ship's query disk (radius 0.05) may leave D's box; 0.06 chart units cover it
            // wherever λ ≥ 5/6 (everywhere in D and its RP² ghosts' reach).
            + 0.06;
        // The largest footprint radius over D: at the centre for κ ≤ 0 (λ smallest there), at
        // the rim for κ > 0.
        let p_max = k.chart_radius(ROCK_RADIUS[0] + BULLET_RADIUS);
        let edge = kappa_geom::c(s.chart_circumradius, 0.0);
        let rho = [Complex::ZERO, edge]
            .iter()
            .filter_map(|z| chart_circle(k.value(), p_max, *z).map(|(_, r)| r))
            .fold(0.0_f64, f64::max);
        // Cells at least a footprint's diameter wide: a footprint meets at most 2 × 2 cells,
        // which the grid fills without a branch (a larger one, if any, takes a slow path).
        let cells = (2.0 * grid_half / (2.0 * rho * (1.0 + SLACK))).floor();
        let grid_n = if (1.0..=64.0).contains(&cells) {
            cells as usize
        } else {
            64
        };
        Self {
            cand_start,
            cand,
            image_start,
            image_normals,
            sides: SideTests::new(s),
            classes,
            grid_half,
            grid_n,
            p_ship_query: k.chart_radius(SHIP_RADIUS - BULLET_RADIUS) * (1.0 + SLACK),
            inv_cell: grid_n as f64 / (2.0 * grid_half),
        }
    }
}
