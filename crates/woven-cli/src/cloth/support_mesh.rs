//! The visible surface of a support: its rounded boxes, capsules and balls as triangle meshes
//! with smooth (analytic) normals and UVs in metres along the surface, so a woven material's
//! density means yarns per metre of upholstery. The floor and rounded cylinders are not meshed
//! (a scene has its own floor and table top).
//!
//! A rounded box is meshed face by face from the outer box: a point `q` on a face moves to
//! `c + r (q - c) / |q - c|` with `c` the point of the inner box (shrunk by the edge radius
//! `r`) nearest to `q`, so the flat middle stays and the band `r` wide along each edge wraps
//! onto the rounding. Each face is one UV panel (u, v along its two axes, measured as arc length
//! over the rounding); panels meet halfway round each rounded edge, a seam as on upholstery.
//! A capsule (a ball: a capsule of length 0) is one panel, u around in metres at its radius, v
//! along its profile from pole to pole (the caps are stretched along u towards the poles).

use glam::{DVec2, DVec3, Vec3};

use super::support::{Solid, Support};

/// Longest step over a flat part (m).
const FLAT_STEP: f64 = 0.25;
/// Steps over a quarter of a rounding.
const ROUND_STEPS: usize = 4;
/// Steps around a capsule.
const AROUND: usize = 32;

/// A mesh: positions, UVs (m), unit normals, counter-clockwise triangles seen from outside.
#[derive(Clone, Debug, Default)]
pub struct SupportMesh {
    /// Positions (m).
    pub positions: Vec<DVec3>,
    /// UVs (m along the surface).
    pub uvs: Vec<DVec2>,
    /// Unit normals.
    pub normals: Vec<Vec3>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
}

impl SupportMesh {
    /// A `rows x cols` grid of vertices from `vertex(i, j)` (position, UV, normal), two
    /// triangles per cell, counter-clockwise when `i` runs along the first and `j` along the
    /// second of two directions whose cross product points out.
    fn grid(
        &mut self,
        cols: usize,
        rows: usize,
        mut vertex: impl FnMut(usize, usize) -> (DVec3, DVec2, DVec3),
    ) {
        let base = self.positions.len() as u32;
        for j in 0..rows {
            for i in 0..cols {
                let (p, uv, n) = vertex(i, j);
                self.positions.push(p);
                self.uvs.push(uv);
                self.normals.push(n.normalize().as_vec3());
            }
        }
        let v = |i: usize, j: usize| base + (j * cols + i) as u32;
        for j in 0..rows - 1 {
            for i in 0..cols - 1 {
                for t in [
                    [v(i, j), v(i + 1, j), v(i + 1, j + 1)],
                    [v(i, j), v(i + 1, j + 1), v(i, j + 1)],
                ] {
                    // A capsule's poles: cells with a collapsed side give one triangle.
                    let [a, b, c] = t.map(|k| self.positions[k as usize]);
                    if (b - a).cross(c - a).length_squared() > 1e-20 {
                        self.triangles.push(t);
                    }
                }
            }
        }
    }
}

/// Samples of `[-h, h]` for a box side with edge radius `r`: the flat middle in steps of at
/// most [`FLAT_STEP`], each band `r` wide in [`ROUND_STEPS`] steps of equal angle.
fn side_samples(h: f64, r: f64) -> Vec<f64> {
    let inner = h - r;
    let flat = ((2.0 * inner / FLAT_STEP).ceil() as usize).max(1);
    let band = |k: usize| r * (k as f64 / ROUND_STEPS as f64 * std::f64::consts::FRAC_PI_4).tan();
    let mut s: Vec<f64> = (0..ROUND_STEPS)
        .rev()
        .map(|k| -inner - band(k + 1))
        .collect();
    s.extend((0..=flat).map(|k| -inner + 2.0 * inner * k as f64 / flat as f64));
    s.extend((1..=ROUND_STEPS).map(|k| inner + band(k)));
    s
}

/// Arc length along a box side from its middle to the sample `q` (on the rounding: the angle
/// of `q - c` times `r`).
fn side_length(q: f64, h: f64, r: f64) -> f64 {
    let inner = h - r;
    if q.abs() <= inner {
        q
    } else {
        q.signum() * (inner + r * ((q.abs() - inner) / r).atan())
    }
}

fn rounded_box(m: &mut SupportMesh, centre: DVec3, half: DVec3, round: f64) {
    let r = round.clamp(1e-6, half.min_element());
    let inner = half - DVec3::splat(r);
    let h = half.to_array();
    for k in 0..3 {
        // Face axes (a, b) with a x b = +e_k; the -e_k face swaps them.
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        for sign in [1.0, -1.0] {
            let (a, b) = if sign > 0.0 { (a, b) } else { (b, a) };
            let (sa, sb) = (side_samples(h[a], r), side_samples(h[b], r));
            m.grid(sa.len(), sb.len(), |i, j| {
                let mut q = [0.0; 3];
                q[k] = sign * h[k];
                q[a] = sa[i];
                q[b] = sb[j];
                let q = DVec3::from_array(q);
                let c = q.clamp(-inner, inner);
                let n = (q - c).normalize();
                let uv = DVec2::new(side_length(sa[i], h[a], r), side_length(sb[j], h[b], r));
                (centre + c + n * r, uv, n)
            });
        }
    }
}

fn capsule(m: &mut SupportMesh, a: DVec3, b: DVec3, radius: f64) {
    let d = b - a;
    let len = d.length();
    let axis = if len > 1e-12 { d / len } else { DVec3::Z };
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    // The profile from the pole below `a` to the pole above `b`: (angle of the normal from
    // -axis, offset of the sphere centre along the axis from a).
    let quarter = ROUND_STEPS * 2;
    let mut profile: Vec<(f64, f64)> = Vec::new();
    for k in 0..=quarter {
        profile.push((k as f64 / quarter as f64 * std::f64::consts::FRAC_PI_2, 0.0));
    }
    let flat = ((len / FLAT_STEP).ceil() as usize).max(1);
    for k in 1..flat {
        profile.push((std::f64::consts::FRAC_PI_2, len * k as f64 / flat as f64));
    }
    for k in 0..=quarter {
        profile.push((
            std::f64::consts::FRAC_PI_2 * (1.0 + k as f64 / quarter as f64),
            len,
        ));
    }
    let mut v = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    let vs: Vec<f64> = profile
        .iter()
        .map(|&(t, s)| {
            if let Some((pt, ps)) = prev {
                v += radius * (t - pt) + (s - ps);
            }
            prev = Some((t, s));
            v
        })
        .collect();
    m.grid(AROUND + 1, profile.len(), |i, j| {
        let phi = i as f64 / AROUND as f64 * std::f64::consts::TAU;
        let (theta, s) = profile[j];
        let radial = e1 * phi.cos() + e2 * phi.sin();
        let n = radial * theta.sin() - axis * theta.cos();
        (
            a + axis * s + n * radius,
            DVec2::new(phi * radius, vs[j]),
            n,
        )
    });
}

/// The meshable solids of `support`, in one mesh.
pub fn support_mesh(support: &Support) -> SupportMesh {
    let mut m = SupportMesh::default();
    for s in &support.solids {
        match *s {
            Solid::RoundedBox {
                centre,
                half,
                round,
            } => rounded_box(&mut m, centre, half, round),
            Solid::Capsule { a, b, radius } => capsule(&mut m, a, b, radius),
            Solid::Sphere { centre, radius } => capsule(&mut m, centre, centre, radius),
            Solid::RoundedCylinder { .. } | Solid::Floor { .. } => {}
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mesh_lies_on_the_support_and_its_uvs_are_metres() {
        let support = Support {
            solids: vec![
                Solid::RoundedBox {
                    centre: DVec3::new(0.1, 0.2, 0.3),
                    half: DVec3::new(0.5, 0.3, 0.2),
                    round: 0.06,
                },
                Solid::Capsule {
                    a: DVec3::new(2.0, 0.0, 0.0),
                    b: DVec3::new(2.0, 0.5, 0.3),
                    radius: 0.05,
                },
            ],
        };
        let m = support_mesh(&support);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(support.distance(*p).abs() < 1e-9, "{p} is off the surface");
            // The normal points out: a step along it leaves the solid by that step.
            let out = support.distance(*p + n.as_dvec3() * 1e-3);
            assert!((out - 1e-3).abs() < 1e-6, "{p}: {out}");
        }
        // Every triangle faces its normals; over the box (the first faces) the UV area matches
        // the area (metres) within the chord error of the roundings.
        let (mut area, mut uv_area) = (0.0, 0.0);
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let face = (b - a).cross(c - a);
            for &i in t {
                assert!(
                    face.dot(m.normals[i as usize].as_dvec3()) > 0.0,
                    "a triangle faces in"
                );
            }
            if a.x < 1.0 {
                let [ta, tb, tc] = t.map(|i| m.uvs[i as usize]);
                area += 0.5 * face.length();
                uv_area += 0.5 * (tb - ta).perp_dot(tc - ta).abs();
            }
        }
        assert!((uv_area / area - 1.0).abs() < 0.02, "{uv_area} / {area}");
    }
}
