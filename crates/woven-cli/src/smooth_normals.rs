//! Smooth per-vertex normals of a triangle mesh: the unit normals of the triangles around a
//! vertex, each weighted by the triangle's angle at that vertex (so a vertex's normal does not
//! depend on how the surface around it is cut into triangles).

use glam::Vec3;

/// One unit normal per position; `triangles` index `positions` and are counter-clockwise seen
/// from the front. A position no valid triangle touches gets `+z`.
pub fn smooth_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let p = t.map(|i| positions[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let Some(n) = n.try_normalize() else {
            continue;
        };
        for k in 0..3 {
            let a = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
            let b = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
            let angle = a.dot(b).clamp(-1.0, 1.0).acos();
            acc[t[k] as usize] += n * angle;
        }
    }
    acc.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corner_of_a_cube_gets_the_diagonal_whatever_the_split() {
        // Three faces of a unit cube meeting at the origin, seen from outside (normals -x,
        // -y, -z); one face is cut into two triangles, the others into one each (a fan of
        // area weights would favour the split face, angles do not).
        let p = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::Z,
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let tris = [[0, 2, 4], [0, 4, 1], [0, 3, 2], [0, 1, 3]];
        let n = smooth_normals(&p, &tris);
        let want = -Vec3::ONE.normalize();
        assert!((n[0] - want).length() < 1e-6, "{}", n[0]);
        assert_eq!(smooth_normals(&[Vec3::ZERO; 3], &[[0, 1, 2]])[0], Vec3::Z);
    }
}
