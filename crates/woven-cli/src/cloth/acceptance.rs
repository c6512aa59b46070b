//! The measures a generated cloth is accepted by, computed on the mesh as written (so the tests
//! can read a committed OBJ and check it): edge strain against the rest lengths (the UVs are
//! rest material coordinates in metres, so an edge's rest length is its UV length), self-
//! intersection of non-adjacent triangles, and penetration into the support.

use glam::{DVec3, Vec2, Vec3};

use super::support::Support;

/// Largest `| |P_a - P_b| / |uv_a - uv_b| - 1 |` over the triangle edges.
pub fn max_strain(positions: &[Vec3], uvs: &[Vec2], triangles: &[[u32; 3]]) -> f64 {
    let mut worst = 0.0f64;
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let rest = f64::from((uvs[a] - uvs[b]).length());
            if rest > 0.0 {
                let len = f64::from((positions[a] - positions[b]).length());
                worst = worst.max((len / rest - 1.0).abs());
            }
        }
    }
    worst
}

/// Deepest point of the cloth's mid-surface inside the support (m, 0 when none), sampled at
/// the vertices, the edge midpoints and the triangle centroids.
pub fn max_penetration(positions: &[Vec3], triangles: &[[u32; 3]], support: &Support) -> f64 {
    let mut worst = 0.0f64;
    let mut probe = |p: Vec3| worst = worst.max(-support.distance(p.as_dvec3()));
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        probe(a);
        probe((a + b) * 0.5);
        probe((a + b + c) / 3.0);
    }
    worst
}

/// Pairs of triangles that share no vertex and intersect. Vertices at the same position are
/// one vertex (a UV seam is not a cut). Candidate pairs come from a uniform grid kept as a
/// sorted list of (cell, triangle).
pub fn self_intersections(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    // Weld equal positions.
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    let bits = |p: Vec3| p.to_array().map(f32::to_bits);
    order.sort_by_key(|&i| bits(positions[i as usize]));
    let mut weld = vec![0u32; positions.len()];
    for k in 1..order.len() {
        let (prev, cur) = (order[k - 1] as usize, order[k] as usize);
        weld[cur] = if bits(positions[prev]) == bits(positions[cur]) {
            weld[prev]
        } else {
            cur as u32
        };
    }
    if let Some(&first) = order.first() {
        weld[first as usize] = first;
    }
    let tris: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| t.map(|i| weld[i as usize]))
        .collect();
    let pos: Vec<DVec3> = positions.iter().map(|p| p.as_dvec3()).collect();
    let cell_size = tris
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| (pos[a as usize] - pos[b as usize]).length())
        .fold(0.0, f64::max)
        .max(1e-9);
    let mut cells: Vec<(u64, u32)> = Vec::new();
    let key = |c: [i64; 3]| -> u64 {
        let b = |v: i64| ((v + (1 << 20)) as u64) & ((1 << 21) - 1);
        (b(c[0]) << 42) | (b(c[1]) << 21) | b(c[2])
    };
    for (ti, t) in tris.iter().enumerate() {
        let p = t.map(|i| pos[i as usize]);
        let lo = (p[0].min(p[1]).min(p[2]) / cell_size).floor();
        let hi = (p[0].max(p[1]).max(p[2]) / cell_size).floor();
        for x in lo.x as i64..=hi.x as i64 {
            for y in lo.y as i64..=hi.y as i64 {
                for z in lo.z as i64..=hi.z as i64 {
                    cells.push((key([x, y, z]), ti as u32));
                }
            }
        }
    }
    cells.sort_unstable();
    let mut candidates = Vec::new();
    let mut s = 0;
    while s < cells.len() {
        let mut e = s;
        while e < cells.len() && cells[e].0 == cells[s].0 {
            e += 1;
        }
        for i in s..e {
            for j in i + 1..e {
                let (a, b) = (cells[i].1, cells[j].1);
                candidates.push((a.min(b), a.max(b)));
            }
        }
        s = e;
    }
    candidates.sort_unstable();
    candidates.dedup();
    candidates
        .into_iter()
        .filter(|&(a, b)| {
            let (ta, tb) = (tris[a as usize], tris[b as usize]);
            !ta.iter().any(|v| tb.contains(v))
                && triangles_intersect(ta.map(|i| pos[i as usize]), tb.map(|i| pos[i as usize]))
        })
        .collect()
}

/// Whether two triangles intersect: an edge of one crosses the other.
pub fn triangles_intersect(a: [DVec3; 3], b: [DVec3; 3]) -> bool {
    (0..3).any(|k| segment_hits_triangle(a[k], a[(k + 1) % 3], b))
        || (0..3).any(|k| segment_hits_triangle(b[k], b[(k + 1) % 3], a))
}

/// Möller-Trumbore on the segment `p`-`q`.
fn segment_hits_triangle(p: DVec3, q: DVec3, t: [DVec3; 3]) -> bool {
    let d = q - p;
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-18 {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - t[0];
    let u = s.dot(h) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(e1);
    let v = d.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let r = e2.dot(qv) * inv;
    (0.0..=1.0).contains(&r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_triangles_are_found_and_neighbours_are_not() {
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            // A triangle piercing the first one.
            Vec3::new(0.2, 0.2, -0.5),
            Vec3::new(0.2, 0.2, 0.5),
            Vec3::new(0.3, 0.9, 0.5),
            // A neighbour sharing an edge with the first, folded up.
            Vec3::new(1.0, 1.0, 0.3),
        ];
        let tris = [[0, 1, 2], [3, 4, 5], [1, 6, 2]];
        assert_eq!(self_intersections(&p, &tris), [(0, 1)]);
        let apart = [[0, 1, 2], [1, 6, 2]];
        assert!(self_intersections(&p, &apart).is_empty());
        let uv = [Vec2::ZERO, Vec2::new(0.5, 0.0), Vec2::new(0.0, 1.0)];
        assert!((max_strain(&p, &uv, &[[0, 1, 2]]) - 1.0).abs() < 1e-6);
        let ball = Support {
            solids: vec![super::super::support::Solid::Sphere {
                centre: DVec3::new(0.0, 0.0, -1.0),
                radius: 1.05,
            }],
        };
        assert!((max_penetration(&p, &[[0, 1, 2]], &ball) - 0.05).abs() < 1e-6);
    }
}
