//! The watertight ray–triangle test (Woop, Benthin and Wald 2013) on triangles stored in SIMD
//! layout.

use glam::{Vec3A, Vec3Swizzles, Vec4, Vec4Swizzles};

/// A triangle laid out for the watertight test: `c[axis]` holds the three vertices'
/// coordinates along `axis` in lanes 0, 1, 2 (lane 3 is padding), so that the per-ray axis
/// permutation is an index and the shear of all three vertices is four-wide SIMD. 48 bytes:
/// four triangles in three cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct SoaTri {
    pub(super) c: [Vec4; 3],
}

const _: () = assert!(size_of::<SoaTri>() == 48 && align_of::<SoaTri>() == 16);

impl SoaTri {
    #[inline]
    pub fn new(v: &[Vec3A; 3]) -> SoaTri {
        let axis = |a: usize| Vec4::new(v[0][a], v[1][a], v[2][a], 0.0);
        SoaTri {
            c: [axis(0), axis(1), axis(2)],
        }
    }
}

/// Per-ray constants of the watertight test (Woop, Benthin and Wald 2013): the axis
/// permutation that makes the largest direction component `z`, the permuted origin and the
/// shear `(sx, sy, sz)` that maps the ray to `+z`, each splatted over four lanes.
#[derive(Clone, Copy)]
pub(crate) struct WoopRay {
    /// `kx, ky, kz` (each < 3).
    pub(super) k: [usize; 3],
    /// Origin components along `kx, ky, kz`.
    pub(super) o: [Vec4; 3],
    /// `sx, sy, sz`.
    pub(super) s: [Vec4; 3],
}

impl WoopRay {
    #[inline]
    pub fn new(org: Vec3A, dir: Vec3A) -> WoopRay {
        let a = dir.abs();
        // The permutation as constant swizzles (no indexing through memory).
        let (k, d, o) = if a.x > a.y && a.x > a.z {
            ([1, 2, 0], dir.yzx(), org.yzx())
        } else if a.y > a.z && !(a.x > a.y) {
            ([2, 0, 1], dir.zxy(), org.zxy())
        } else {
            ([0, 1, 2], dir, org)
        };
        // Swap to keep the winding (and so the sign convention of the edge functions).
        let (k, d, o) = if d.z < 0.0 {
            ([k[1], k[0], k[2]], d.yxz(), o.yxz())
        } else {
            (k, d, o)
        };
        let sz = 1.0 / d.z;
        let (sx, sy) = (d.x * sz, d.y * sz);
        WoopRay {
            k,
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            s: [Vec4::splat(sx), Vec4::splat(sy), Vec4::splat(sz)],
        }
    }

    /// [`WoopRay::intersect_soa`] on a triangle given by its vertices.
    #[cfg(test)]
    pub fn intersect(&self, v: &[Vec3A; 3], tmin: f32, tmax: f32) -> Option<(f32, f32, f32)> {
        self.intersect_soa(&SoaTri::new(v), tmin, tmax)
    }

    /// `(t, b1, b2)` of the hit with `p = (1−b1−b2) v0 + b1 v1 + b2 v2`, if `tmin < t < tmax`:
    /// the sheared vertices of all three vertices at once ([`WoopRay::shear`]), then the three
    /// edge functions at once.
    #[inline(always)]
    pub fn intersect_soa(&self, tri: &SoaTri, tmin: f32, tmax: f32) -> Option<(f32, f32, f32)> {
        let (px, py, pz) = self.shear(tri);
        let e = edge_functions(px, py);
        let (u, v, w) = if e.cmpeq(Vec4::ZERO).bitmask() & 7 == 0 {
            // No edge function is zero: the point is inside (or the triangle seen from behind)
            // iff all three have one sign, one mask test instead of six compare-and-branches.
            // (A NaN lane counts as positive here and as neither sign in the general test
            // below; either way `det` is NaN and `hit` returns `None`.)
            let neg = e.cmplt(Vec4::ZERO).bitmask() & 7;
            if neg != 0 && neg != 7 {
                return None;
            }
            (e.x, e.y, e.z)
        } else {
            // On an edge in single precision: decide in double precision (watertight).
            let (u, v, w) = edge_functions_f64(px, py);
            if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
                return None;
            }
            (u, v, w)
        };
        hit(u, v, w, pz, tmin, tmax)
    }

    /// The vertices of `tri` relative to the ray origin, sheared so that the ray runs along
    /// `+z`: `x' = v[kx] − sx v[kz]`, `y' = v[ky] − sy v[kz]`, `z' = sz v[kz]`, the three
    /// vertices in lanes 0, 1, 2.
    #[inline(always)]
    fn shear(&self, tri: &SoaTri) -> (Vec4, Vec4, Vec4) {
        // SAFETY: `k` is one of the constant permutations of `WoopRay::new`, so each entry is
        // below 3 (indexing without the bounds checks).
        let row = |a: usize| unsafe { *tri.c.get_unchecked(a) };
        let dz = row(self.k[2]) - self.o[2];
        let px = (row(self.k[0]) - self.o[0]) - self.s[0] * dz;
        let py = (row(self.k[1]) - self.o[1]) - self.s[1] * dz;
        (px, py, self.s[2] * dz)
    }
}

/// Lanes 0, 1, 2: the edge functions `u = c.x b.y − c.y b.x` (weight of v0), `v = a.x c.y −
/// a.y c.x` (of v1), `w = b.x a.y − b.y a.x` (of v2), with `a, b, c` the sheared vertices
/// (lanes 0, 1, 2 of `px`, `py`).
#[inline(always)]
fn edge_functions(px: Vec4, py: Vec4) -> Vec4 {
    px.zxyw() * py.yzxw() - py.zxyw() * px.yzxw()
}

/// [`edge_functions`] in double precision (exact for single-precision inputs), rounded to
/// single precision.
#[inline(always)]
fn edge_functions_f64(px: Vec4, py: Vec4) -> (f32, f32, f32) {
    let (ax, ay, bx, by, cx, cy) = (
        px.x as f64,
        py.x as f64,
        px.y as f64,
        py.y as f64,
        px.z as f64,
        py.z as f64,
    );
    (
        (cx * by - cy * bx) as f32,
        (ax * cy - ay * cx) as f32,
        (bx * ay - by * ax) as f32,
    )
}

/// `(t, b1, b2)` from edge functions `(u, v, w)` of one sign and the sheared depths `pz`, if
/// `tmin < t < tmax` (`u` weights v0, `v` v1, `w` v2).
#[inline(always)]
fn hit(u: f32, v: f32, w: f32, pz: Vec4, tmin: f32, tmax: f32) -> Option<(f32, f32, f32)> {
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let t = (u * pz.x + v * pz.y + w * pz.z) * inv;
    if !(t > tmin && t < tmax) {
        return None;
    }
    Some((t, v * inv, w * inv))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::sampler::Sampler;

    /// A z = 0 grid of 2n² triangles over [−1, 1]² sharing edges and vertices.
    pub(in crate::accel) fn grid(n: usize) -> Vec<[Vec3A; 3]> {
        let mut t = Vec::new();
        let p = |i: usize, j: usize| {
            Vec3A::new(
                -1.0 + 2.0 * i as f32 / n as f32,
                -1.0 + 2.0 * j as f32 / n as f32,
                0.0,
            )
        };
        for j in 0..n {
            for i in 0..n {
                t.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                t.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
            }
        }
        t
    }

    /// The watertight test written plainly: the edge functions' signs compared one by one, for
    /// both the single- and double-precision edges (the test checks the one-mask version
    /// against it).
    fn intersect_reference(w: &WoopRay, tri: &SoaTri, tmin: f32, tmax: f32) -> Option<[u32; 3]> {
        let (px, py, pz) = w.shear(tri);
        let e = edge_functions(px, py);
        let (u, v, ww) = if e.cmpeq(Vec4::ZERO).bitmask() & 7 != 0 {
            edge_functions_f64(px, py)
        } else {
            (e.x, e.y, e.z)
        };
        if (u < 0.0 || v < 0.0 || ww < 0.0) && (u > 0.0 || v > 0.0 || ww > 0.0) {
            return None;
        }
        hit(u, v, ww, pz, tmin, tmax).map(|(t, b1, b2)| [t, b1, b2].map(f32::to_bits))
    }

    /// The one-mask sign test returns the reference test's answers bit for bit: random
    /// triangles and rays, rays through the shared vertices and edges of a grid (edge functions
    /// exactly zero: the double-precision path), triangles seen from both sides, degenerate
    /// triangles (collinear or repeated vertices) and vertices with infinite or NaN coordinates.
    #[test]
    fn sign_mask_test_matches_the_componentwise_test_bit_for_bit() {
        let mut rng = Sampler::new(3, 11, 0, 0);
        let bits = |h: Option<(f32, f32, f32)>| h.map(|(t, b1, b2)| [t, b1, b2].map(f32::to_bits));
        let mut cases = Vec::new();
        for _ in 0..20000 {
            let c = Vec3A::from(rng.sphere());
            let mut v = [0; 3].map(|_| c + Vec3A::from(rng.sphere()) * rng.range(0.0, 0.5));
            match rng.next_u32() % 8 {
                0 => v[2] = v[0] + (v[1] - v[0]) * rng.range(-1.0, 2.0),
                1 => v[1] = v[0],
                2 => v[rng.next_u32() as usize % 3].x = f32::INFINITY,
                3 => v[rng.next_u32() as usize % 3].y = f32::NAN,
                _ => {}
            }
            let o = Vec3A::from(rng.sphere() * 3.0);
            // A point of the triangle's plane near it (inside about half the time).
            let (b1, b2) = (rng.range(-0.2, 1.0), rng.range(-0.2, 1.0));
            let target = v[0] + (v[1] - v[0]) * b1 + (v[2] - v[0]) * (b2 * (1.0 - b1));
            cases.push((v, o, (target - o).normalize()));
        }
        // Through grid vertices and edge midpoints.
        for t in grid(4) {
            for k in 0..6 {
                let p = if k < 3 {
                    t[k]
                } else {
                    (t[k - 3] + t[(k - 2) % 3]) * 0.5
                };
                let o = Vec3A::new(0.3, -0.7, 2.0);
                cases.push((t, o, (p - o).normalize()));
                cases.push((t, p + Vec3A::Z, Vec3A::NEG_Z));
            }
        }
        let (mut hits, mut exact_edges) = (0, 0);
        for (v, o, d) in cases {
            let w = WoopRay::new(o, d);
            let tri = SoaTri::new(&v);
            for (tmin, tmax) in [(0.0, f32::INFINITY), (0.5, 2.5)] {
                let got = bits(w.intersect_soa(&tri, tmin, tmax));
                assert_eq!(
                    got,
                    intersect_reference(&w, &tri, tmin, tmax),
                    "{v:?} {o} {d}"
                );
                hits += got.is_some() as u32;
            }
            let (px, py, _) = w.shear(&tri);
            let e = edge_functions(px, py);
            exact_edges += (e.cmpeq(Vec4::ZERO).bitmask() & 7 != 0) as u32;
        }
        assert!(
            hits > 5000 && exact_edges > 100,
            "{hits} hits, {exact_edges} exact edges"
        );
    }
}
