//! Triangle meshes with UVs and per-vertex tangents `dP/dU`, `dP/dV`, plus built-in shapes.
//!
//! The woven material (docs/model.md §9) maps warp/weft along `u`/`v`, so every mesh carries the
//! surface derivatives `dP/dU` and `dP/dV`: per triangle from its UVs, and per vertex as the
//! average of the triangles sharing the vertex (interpolated at a hit).

use glam::{Vec2, Vec3};

use std::fmt;

/// Largest segment count accepted by the built-in shapes (per axis).
pub const MAX_SEGMENTS: u32 = 4096;

/// An indexed triangle mesh in its own (object) space.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Optional per-vertex shading normals (unit); the geometric normal is used when absent.
    pub normals: Option<Vec<Vec3>>,
    /// Optional per-vertex texture coordinates; a fixed per-triangle layout
    /// `(0,0), (1,0), (0,1)` is used when absent.
    pub uvs: Option<Vec<Vec2>>,
    /// Counter-clockwise triangles (front face: `(p1 − p0) × (p2 − p0)`).
    pub indices: Vec<[u32; 3]>,
    /// Per-vertex `dP/dU` (average of adjacent triangles), filled by [`Mesh::new`].
    pub dpdu: Vec<Vec3>,
    /// Per-vertex `dP/dV` (average of adjacent triangles), filled by [`Mesh::new`].
    pub dpdv: Vec<Vec3>,
}

/// Default UVs of a triangle without UVs.
const DEFAULT_UVS: [Vec2; 3] = [Vec2::ZERO, Vec2::X, Vec2::Y];

/// An optional per-vertex attribute must have one finite value per vertex.
fn check_attribute<T>(
    values: &[T],
    n: usize,
    attribute: &'static str,
    element: &'static str,
    finite: impl Fn(&T) -> bool,
) -> Result<(), MeshError> {
    if values.len() != n {
        return Err(MeshError::LengthMismatch {
            attribute,
            len: values.len(),
            expected: n,
        });
    }
    match values.iter().position(|v| !finite(v)) {
        Some(index) => Err(MeshError::NonFinite {
            attribute: element,
            index,
        }),
        None => Ok(()),
    }
}

impl Mesh {
    /// Validates the arrays and computes per-vertex `dP/dU`, `dP/dV`.
    ///
    /// Errors when an index is out of range, an attribute array's length differs from
    /// `positions`, a value is not finite, or the mesh has no triangle.
    pub fn new(
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        uvs: Option<Vec<Vec2>>,
        indices: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        let n = positions.len();
        if indices.is_empty() {
            return Err(MeshError::Empty);
        }
        if n > u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite {
                attribute: "position",
                index: i,
            });
        }
        if let Some(ns) = &normals {
            check_attribute(ns, n, "normals", "normal", |v| v.is_finite())?;
        }
        if let Some(uv) = &uvs {
            check_attribute(uv, n, "uvs", "uv", |v| v.is_finite())?;
        }
        for (t, tri) in indices.iter().enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        index: i,
                        vertex_count: n,
                    });
                }
            }
        }
        let mut mesh = Mesh {
            positions,
            normals,
            uvs,
            indices,
            dpdu: Vec::new(),
            dpdv: Vec::new(),
        };
        mesh.compute_vertex_tangents();
        Ok(mesh)
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The UVs of triangle `t`'s corners.
    #[inline]
    pub fn triangle_uvs(&self, t: usize) -> [Vec2; 3] {
        match &self.uvs {
            Some(uv) => {
                let [a, b, c] = self.indices[t];
                [uv[a as usize], uv[b as usize], uv[c as usize]]
            }
            None => DEFAULT_UVS,
        }
    }

    /// Per-triangle `(dP/dU, dP/dV)` from positions and UVs (pbrt's solve of the 2×2 UV system);
    /// for degenerate UVs an arbitrary frame around the geometric normal scaled to the edge length.
    pub fn triangle_tangents(&self, t: usize) -> (Vec3, Vec3) {
        let [a, b, c] = self.indices[t];
        let (p0, p1, p2) = (
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        );
        let [uv0, uv1, uv2] = self.triangle_uvs(t);
        triangle_dpduv(p0, p1, p2, uv0, uv1, uv2)
    }

    /// Area of triangle `t` in object space.
    pub fn triangle_area(&self, t: usize) -> f32 {
        let [a, b, c] = self.indices[t];
        let (p0, p1, p2) = (
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        );
        0.5 * (p1 - p0).cross(p2 - p0).length()
    }

    fn compute_vertex_tangents(&mut self) {
        let n = self.positions.len();
        let mut du = vec![Vec3::ZERO; n];
        let mut dv = vec![Vec3::ZERO; n];
        for t in 0..self.indices.len() {
            let (a, b) = self.triangle_tangents(t);
            for &i in &self.indices[t] {
                du[i as usize] += a;
                dv[i as usize] += b;
            }
        }
        // Average (count is implicit: the sum divided by the count has the same direction; use
        // the mean magnitude so interpolated derivatives keep world-per-UV units).
        let mut count = vec![0u32; n];
        for tri in &self.indices {
            for &i in tri {
                count[i as usize] += 1;
            }
        }
        for i in 0..n {
            let c = count[i].max(1) as f32;
            du[i] /= c;
            dv[i] /= c;
        }
        self.dpdu = du;
        self.dpdv = dv;
    }

    /// A `width × height` rectangle in the `z = 0` plane centred at the origin, normal `+z`,
    /// `u` along `+x` and `v` along `+y` over `[0, 1]²`, split into `segments_x × segments_y`
    /// quads.
    pub fn rectangle(
        width: f32,
        height: f32,
        segments_x: u32,
        segments_y: u32,
    ) -> Result<Mesh, MeshError> {
        check_size("width", width)?;
        check_size("height", height)?;
        check_segments("segments_x", segments_x, 1)?;
        check_segments("segments_y", segments_y, 1)?;
        let (nx, ny) = (segments_x as usize, segments_y as usize);
        let mut p = Vec::with_capacity((nx + 1) * (ny + 1));
        let mut uv = Vec::with_capacity(p.capacity());
        for j in 0..=ny {
            for i in 0..=nx {
                let (u, v) = (i as f32 / nx as f32, j as f32 / ny as f32);
                p.push(Vec3::new((u - 0.5) * width, (v - 0.5) * height, 0.0));
                uv.push(Vec2::new(u, v));
            }
        }
        let normals = vec![Vec3::Z; p.len()];
        let idx = grid_indices(nx, ny, nx + 1);
        Mesh::new(p, Some(normals), Some(uv), idx)
    }

    /// An axis-aligned box of the given full extents centred at the origin, outward normals,
    /// each face with its own `[0, 1]²` UVs.
    pub fn cuboid(size: Vec3) -> Result<Mesh, MeshError> {
        check_size("size.x", size.x)?;
        check_size("size.y", size.y)?;
        check_size("size.z", size.z)?;
        let h = size * 0.5;
        let mut p = Vec::new();
        let mut nrm = Vec::new();
        let mut uv = Vec::new();
        let mut idx = Vec::new();
        // (normal, u axis, v axis): u × v = normal so triangles are counter-clockwise.
        let faces = [
            (Vec3::X, Vec3::NEG_Z, Vec3::Y),
            (Vec3::NEG_X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::X, Vec3::NEG_Z),
            (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
        ];
        for (n, a, b) in faces {
            let base = p.len() as u32;
            for (su, sv) in [(0.0f32, 0.0f32), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
                let q = n + a * (2.0 * su - 1.0) + b * (2.0 * sv - 1.0);
                p.push(q * h);
                nrm.push(n);
                uv.push(Vec2::new(su, sv));
            }
            idx.push([base, base + 1, base + 2]);
            idx.push([base, base + 2, base + 3]);
        }
        Mesh::new(p, Some(nrm), Some(uv), idx)
    }

    /// A UV sphere of `radius` centred at the origin with `segments_u` longitudes (≥ 3) and
    /// `segments_v` latitudes (≥ 2); `u = φ / 2π` around `+z`, `v = θ / π` from the south pole
    /// (`−z`, `v = 0`) to the north pole (`+z`, `v = 1`); outward normals.
    pub fn sphere(radius: f32, segments_u: u32, segments_v: u32) -> Result<Mesh, MeshError> {
        check_size("radius", radius)?;
        check_segments("segments_u", segments_u, 3)?;
        check_segments("segments_v", segments_v, 2)?;
        let (nu, nv) = (segments_u as usize, segments_v as usize);
        let mut p = Vec::with_capacity((nu + 1) * (nv + 1));
        let mut nrm = Vec::with_capacity(p.capacity());
        let mut uv = Vec::with_capacity(p.capacity());
        for j in 0..=nv {
            let v = j as f32 / nv as f32;
            let theta = std::f32::consts::PI * (1.0 - v);
            let (st, ct) = if j == 0 {
                (0.0, -1.0)
            } else if j == nv {
                (0.0, 1.0)
            } else {
                theta.sin_cos()
            };
            for i in 0..=nu {
                let u = i as f32 / nu as f32;
                let (sp, cp) = (std::f32::consts::TAU * u).sin_cos();
                let n = Vec3::new(st * cp, st * sp, ct);
                p.push(n * radius);
                nrm.push(n);
                uv.push(Vec2::new(u, v));
            }
        }
        let row = nu + 1;
        let mut idx = Vec::with_capacity(nu * nv * 2);
        for j in 0..nv {
            for i in 0..nu {
                let a = (j * row + i) as u32;
                let b = a + 1;
                let c = a + row as u32 + 1;
                let d = a + row as u32;
                idx.push([a, b, c]);
                idx.push([a, c, d]);
            }
        }
        // Remove degenerate (zero-area) triangles at the poles.
        idx.retain(|t| {
            let (p0, p1, p2) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
            (p1 - p0).cross(p2 - p0).length_squared() > 0.0
        });
        Mesh::new(p, Some(nrm), Some(uv), idx)
    }

    /// An open cylinder of `radius` around the `z` axis from `z = 0` to `z = height`,
    /// `segments` around (≥ 3); `u = φ / 2π`, `v = z / height`; outward normals.
    pub fn cylinder(radius: f32, height: f32, segments: u32) -> Result<Mesh, MeshError> {
        check_size("radius", radius)?;
        check_size("height", height)?;
        check_segments("segments", segments, 3)?;
        let n = segments as usize;
        let mut p = Vec::with_capacity(2 * (n + 1));
        let mut nrm = Vec::with_capacity(2 * (n + 1));
        let mut uv = Vec::with_capacity(2 * (n + 1));
        for j in 0..2 {
            for i in 0..=n {
                let u = i as f32 / n as f32;
                let (s, c) = (std::f32::consts::TAU * u).sin_cos();
                p.push(Vec3::new(radius * c, radius * s, height * j as f32));
                nrm.push(Vec3::new(c, s, 0.0));
                uv.push(Vec2::new(u, j as f32));
            }
        }
        let idx = grid_indices(n, 1, n + 1);
        Mesh::new(p, Some(nrm), Some(uv), idx)
    }

    /// A disk of `radius` in the `z = 0` plane, normal `+z`, `segments` around (≥ 3); planar
    /// UVs `u = (x / r + 1) / 2`, `v = (y / r + 1) / 2` (so `dP/dU` is along `+x`).
    pub fn disk(radius: f32, segments: u32) -> Result<Mesh, MeshError> {
        check_size("radius", radius)?;
        check_segments("segments", segments, 3)?;
        let n = segments as usize;
        let mut p = vec![Vec3::ZERO];
        let mut uv = vec![Vec2::splat(0.5)];
        for i in 0..n {
            let (s, c) = (std::f32::consts::TAU * i as f32 / n as f32).sin_cos();
            p.push(Vec3::new(radius * c, radius * s, 0.0));
            uv.push(Vec2::new(0.5 * (c + 1.0), 0.5 * (s + 1.0)));
        }
        let idx = (0..n as u32)
            .map(|i| [0, 1 + i, 1 + (i + 1) % n as u32])
            .collect();
        let normals = vec![Vec3::Z; p.len()];
        Mesh::new(p, Some(normals), Some(uv), idx)
    }
}

/// `(dP/dU, dP/dV)` of a triangle from its positions and UVs.
pub fn triangle_dpduv(
    p0: Vec3,
    p1: Vec3,
    p2: Vec3,
    uv0: Vec2,
    uv1: Vec2,
    uv2: Vec2,
) -> (Vec3, Vec3) {
    let (duv02, duv12) = (uv0 - uv2, uv1 - uv2);
    let (dp02, dp12) = (p0 - p2, p1 - p2);
    let det = duv02.x * duv12.y - duv02.y * duv12.x;
    let ng = (p1 - p0).cross(p2 - p0);
    if det.abs() > 1e-12 {
        let inv = 1.0 / det;
        let dpdu = (dp02 * duv12.y - dp12 * duv02.y) * inv;
        let dpdv = (dp12 * duv02.x - dp02 * duv12.x) * inv;
        if dpdu.is_finite() && dpdv.is_finite() && dpdu.cross(dpdv).length_squared() > 0.0 {
            return (dpdu, dpdv);
        }
    }
    let n = ng.normalize_or(Vec3::Z);
    let f = woven_core::Frame::from_normal(n);
    let s = (p1 - p0).length().max(1e-12);
    (f.t * s, f.b * s)
}

fn grid_indices(nx: usize, ny: usize, row: usize) -> Vec<[u32; 3]> {
    let mut idx = Vec::with_capacity(nx * ny * 2);
    for j in 0..ny {
        for i in 0..nx {
            let a = (j * row + i) as u32;
            let b = a + 1;
            let c = a + row as u32 + 1;
            let d = a + row as u32;
            idx.push([a, b, c]);
            idx.push([a, c, d]);
        }
    }
    idx
}

fn check_size(what: &'static str, v: f32) -> Result<(), MeshError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(MeshError::BadParameter { what, value: v })
    }
}

fn check_segments(what: &'static str, v: u32, min: u32) -> Result<(), MeshError> {
    if (min..=MAX_SEGMENTS).contains(&v) {
        Ok(())
    } else {
        Err(MeshError::BadSegments {
            what,
            value: v,
            min,
            max: MAX_SEGMENTS,
        })
    }
}

/// A mesh could not be built.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum MeshError {
    /// The mesh has no triangle.
    Empty,
    /// More vertices than a `u32` index can address.
    TooLarge,
    /// A vertex attribute is NaN or infinite.
    NonFinite {
        /// Which attribute (`position`, `normal`, `uv`).
        attribute: &'static str,
        /// The vertex index.
        index: usize,
    },
    /// An attribute array does not have one entry per position.
    LengthMismatch {
        /// Which array.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The number of positions.
        expected: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The offending index.
        index: u32,
        /// The number of vertices.
        vertex_count: usize,
    },
    /// A size parameter of a built-in shape is not finite and positive.
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f32,
    },
    /// A segment count of a built-in shape is out of range.
    BadSegments {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: u32,
        /// Smallest accepted value.
        min: u32,
        /// Largest accepted value.
        max: u32,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Empty => write!(f, "mesh has no triangles"),
            MeshError::TooLarge => write!(f, "mesh has more vertices than u32 indices can address"),
            MeshError::NonFinite { attribute, index } => {
                write!(f, "{attribute} of vertex {index} is not finite")
            }
            MeshError::LengthMismatch {
                attribute,
                len,
                expected,
            } => write!(
                f,
                "{attribute} has {len} entries, expected {expected} (one per position)"
            ),
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertex_count,
            } => write!(
                f,
                "triangle {triangle} uses vertex {index}, but the mesh has {vertex_count} vertices"
            ),
            MeshError::BadParameter { what, value } => {
                write!(f, "{what} = {value} must be finite and > 0")
            }
            MeshError::BadSegments {
                what,
                value,
                min,
                max,
            } => write!(f, "{what} = {value} must be in [{min}, {max}]"),
        }
    }
}

impl std::error::Error for MeshError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn total_area(m: &Mesh) -> f32 {
        (0..m.triangle_count()).map(|t| m.triangle_area(t)).sum()
    }

    #[test]
    fn shapes_have_expected_area_and_orientation() {
        let r = Mesh::rectangle(2.0, 3.0, 4, 2).unwrap();
        assert!((total_area(&r) - 6.0).abs() < 1e-4);
        let s = Mesh::sphere(1.0, 128, 64).unwrap();
        let a = total_area(&s);
        assert!((a - 4.0 * std::f32::consts::PI).abs() < 0.01 * a, "{a}");
        let c = Mesh::cuboid(Vec3::new(1.0, 2.0, 3.0)).unwrap();
        assert!((total_area(&c) - 2.0 * (2.0 + 3.0 + 6.0)).abs() < 1e-4);
        let d = Mesh::disk(1.0, 256).unwrap();
        assert!((total_area(&d) - std::f32::consts::PI).abs() < 1e-3);
        let y = Mesh::cylinder(1.0, 2.0, 256).unwrap();
        assert!((total_area(&y) - 4.0 * std::f32::consts::PI).abs() < 1e-3);
        // Winding agrees with the stored outward normals.
        for m in [&r, &s, &c, &d, &y] {
            let ns = m.normals.as_ref().unwrap();
            for tri in &m.indices {
                let (p0, p1, p2) = (
                    m.positions[tri[0] as usize],
                    m.positions[tri[1] as usize],
                    m.positions[tri[2] as usize],
                );
                let ng = (p1 - p0).cross(p2 - p0);
                assert!(ng.dot(ns[tri[0] as usize]) > 0.0);
            }
        }
    }

    #[test]
    fn tangents_follow_uv_axes() {
        let r = Mesh::rectangle(2.0, 4.0, 1, 1).unwrap();
        for i in 0..r.positions.len() {
            assert!((r.dpdu[i] - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
            assert!((r.dpdv[i] - Vec3::new(0.0, 4.0, 0.0)).length() < 1e-5);
        }
        // On the sphere dP/dU points along +φ: perpendicular to the normal (away from the
        // u seam, where a vertex sees only the chords on one side).
        let s = Mesh::sphere(1.0, 32, 16).unwrap();
        for i in 0..s.positions.len() {
            let n = s.normals.as_ref().unwrap()[i];
            let u = s.uvs.as_ref().unwrap()[i].x;
            if n.z.abs() < 0.9 && u > 0.0 && u < 1.0 {
                assert!(s.dpdu[i].normalize().dot(n).abs() < 0.05);
                assert!(s.dpdu[i].normalize().dot(Vec3::Z.cross(n).normalize()) > 0.95);
            }
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(Mesh::sphere(-1.0, 8, 8).is_err());
        assert!(Mesh::sphere(1.0, 2, 8).is_err());
        assert!(Mesh::rectangle(f32::NAN, 1.0, 1, 1).is_err());
        assert!(Mesh::new(vec![Vec3::ZERO; 2], None, None, vec![[0, 1, 2]]).is_err());
        assert!(Mesh::new(vec![Vec3::ZERO; 3], Some(vec![]), None, vec![[0, 1, 2]]).is_err());
    }
}
