//! Eight-ray queries for the wide path ([`crate::wide`]): [`Accel::closest8`] and
//! [`Accel::occluded8`] answer eight rays at once, lane `i` returning exactly the bits of the
//! single-ray [`Accel::closest`] / [`Accel::occluded`] for lane `i`'s ray.
//!
//! - The flat list (at most `FLAT_MAX` triangles, e.g. the Mitsuba quads) on AVX2 CPUs: every
//!   triangle is tested against all eight rays in one pass, the watertight test of
//!   [`super::WoopRay::intersect_soa`] in structure-of-arrays form over the rays. Each lane has
//!   its own axis permutation, so each vertex is broadcast to both 128-bit halves and its
//!   coordinates picked per lane by `vpermilps`; then the same IEEE operations in the same
//!   order as the scalar test. Lanes whose single-precision edge function is exactly zero take
//!   the scalar double-precision decision (as the scalar test does). Triangles are tested in
//!   slot order, as by the single-ray loop, so ties resolve the same way.
//! - The 8-wide BVH (`Bvh::B8`), packets whose active directions lie in one octant (camera
//!   rays, shadow rays to one light): one traversal for the packet while more than
//!   [`SOLO_LANES`] lanes enter a node (each child box tested against all of them, the box
//!   test's operations lane by lane; leaves by the eight-lane triangle test), then a
//!   single-ray traversal per lane for the subtree where the lanes have parted. Each lane
//!   tests every box and triangle its single-ray query would need, so its nearest `t` is the
//!   same; lanes that met a triangle at exactly their closest `t` so far (a tie, whose winner
//!   depends on the visiting order) are answered again by the single-ray query. Other packets
//!   (bounce rays) run the single-ray query per lane.
//! - Every other layout: a loop over the single-ray queries (lane order; identical by
//!   construction).
//!
//! Measured (callgrind, instructions per ray inside the query loop, scratch driver with the
//! cross-check scenes' geometry, camera and light, 128² camera rays as 8 jittered samples per
//! pixel, shadow rays from their hits to the point light; single-ray loop → packet): quad
//! camera 189 → 48, shadow (any hit) 124 → 43; 64 × 32 sphere on a floor camera 343 → 250,
//! shadow 365 → 278; 317 × 317 sphere (200k triangles) camera 364 → 279, shadow 445 → 368;
//! bounce rays (random hemisphere directions) unchanged but for the octant test (+1 to +2 %).

// Until the wide path (`crate::wide`) calls the queries.

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;

use glam::Vec3;
#[cfg(target_arch = "x86_64")]
use glam::{Vec3A, Vec4};

use super::bvh8::STACK8;
use super::{Accel, LEAF, LEAF_COUNT_BITS, LEAF_MAX_COUNT, Stack, stack_items};
#[cfg(target_arch = "x86_64")]
use super::{
    Bvh, WoopRay,
    bvh8::{Bvh8, Node8},
};

/// Lanes of a packet.
pub(crate) const LANES: usize = 8;

/// Eight rays in structure-of-arrays form (rows of eight, 32-byte aligned): origins `o[axis]`,
/// directions `d[axis]` (need not be normalised; `−0.0` components are treated as `+0.0`, as
/// by the single-ray queries), the open interval `(tmin, tmax)` and the slot to skip
/// (`u32::MAX`: none). Lanes not in the `active` mask of a query may hold anything (NaN
/// included).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub(crate) struct RayPacket8 {
    /// Origin components, one row per axis.
    pub o: [[f32; LANES]; 3],
    /// Direction components, one row per axis.
    pub d: [[f32; LANES]; 3],
    /// Lower end of the open hit interval.
    pub tmin: [f32; LANES],
    /// Upper end of the open hit interval.
    pub tmax: [f32; LANES],
    /// Slot never reported (the triangle a ray leaves), `u32::MAX` for none.
    pub skip: [u32; LANES],
}

impl RayPacket8 {
    #[cfg(test)]
    /// Sets lane `i` to the ray `o + t d`, `t ∈ (tmin, tmax)`, skipping slot `skip`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, o: Vec3, d: Vec3, tmin: f32, tmax: f32, skip: u32) {
        for a in 0..3 {
            self.o[a][i] = o[a];
            self.d[a][i] = d[a];
        }
        self.tmin[i] = tmin;
        self.tmax[i] = tmax;
        self.skip[i] = skip;
    }

    /// Origin of lane `i`.
    #[inline(always)]
    pub fn origin(&self, i: usize) -> Vec3 {
        Vec3::new(self.o[0][i], self.o[1][i], self.o[2][i])
    }

    /// Direction of lane `i`.
    #[inline(always)]
    pub fn dir(&self, i: usize) -> Vec3 {
        Vec3::new(self.d[0][i], self.d[1][i], self.d[2][i])
    }
}

/// Closest hits of a [`RayPacket8`]: lane `i` is `(slot, t, b1, b2)` of
/// [`Accel::closest`]; a lane without a hit (or not active) has `slot == u32::MAX`, `t` the
/// lane's `tmax` and `b1 = b2 = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct HitPacket8 {
    /// Hit slot, `u32::MAX` for none.
    pub slot: [u32; LANES],
    /// Hit distance (the ray's `tmax` without a hit).
    pub t: [f32; LANES],
    /// Barycentric weight of the slot's second vertex.
    pub b1: [f32; LANES],
    /// Barycentric weight of the slot's third vertex.
    pub b2: [f32; LANES],
}

impl HitPacket8 {
    /// No lane hit, distances zero (a packet to be filled lane by lane).
    pub(crate) const NONE: HitPacket8 = HitPacket8 {
        slot: [u32::MAX; LANES],
        t: [0.0; LANES],
        b1: [0.0; LANES],
        b2: [0.0; LANES],
    };

    /// No lane hit (distances at the rays' `tmax`).
    #[inline(always)]
    fn miss(r: &RayPacket8) -> HitPacket8 {
        HitPacket8 {
            t: r.tmax,
            ..HitPacket8::NONE
        }
    }

    #[cfg(test)]
    /// Lane `i` as the single-ray query's answer.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Option<(u32, f32, f32, f32)> {
        (self.slot[i] != u32::MAX).then_some((self.slot[i], self.t[i], self.b1[i], self.b2[i]))
    }
}

impl Accel {
    /// Closest hits of the active lanes of `r` (bit `i` of `active` = lane `i`): lane `i` is
    /// `self.closest(o_i, d_i, tmin_i, tmax_i, skip_i)`, bit for bit (see [`HitPacket8`] for
    /// lanes without a hit).
    #[inline]
    pub(crate) fn closest8(&self, r: &RayPacket8, active: u8) -> HitPacket8 {
        #[cfg(target_arch = "x86_64")]
        match &self.bvh {
            // SAFETY: `avx2` is only set, and `B8` only built, when the CPU supports AVX2.
            Bvh::Flat { avx2: true } => {
                return unsafe { flat_closest8_avx2(&self.tris, r, active) };
            }
            Bvh::B8(b) if unsafe { coherent(r, active) } => {
                return unsafe { b8_closest8_avx2(self, b, r, active).0 };
            }
            _ => {}
        }
        self.closest8_lanes(r, active)
    }

    /// Whether packets of coherent rays (camera rays) cost less traced together than traced
    /// with other rays: the 8-wide BVH's packet traversal (coherent packets only). The flat
    /// list tests all eight lanes in one pass whatever their directions.
    #[inline]
    pub(crate) fn packets_pay(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        if let Bvh::B8(_) = &self.bvh {
            return true;
        }
        false
    }

    #[cfg(test)]
    /// [`Accel::closest8`] and the mask of lanes whose packet traversal met a triangle at
    /// exactly the `t` of its closest hit so far and was therefore answered again by the
    /// single-ray query (always 0 but for the 8-wide BVH's packet traversal); diagnostics.
    pub(crate) fn closest8_ties(&self, r: &RayPacket8, active: u8) -> (HitPacket8, u8) {
        #[cfg(target_arch = "x86_64")]
        if let Bvh::B8(b) = &self.bvh {
            // SAFETY: `B8` is only built when the CPU supports AVX2.
            if unsafe { coherent(r, active) } {
                return unsafe { b8_closest8_avx2(self, b, r, active) };
            }
        }
        (self.closest8(r, active), 0)
    }

    /// Bit `i` set iff lane `i` is active and `self.occluded(o_i, d_i, tmin_i, tmax_i, skip_i)`.
    #[inline]
    pub(crate) fn occluded8(&self, r: &RayPacket8, active: u8) -> u8 {
        #[cfg(target_arch = "x86_64")]
        match &self.bvh {
            // SAFETY: `avx2` is only set, and `B8` only built, when the CPU supports AVX2.
            Bvh::Flat { avx2: true } => {
                return unsafe { flat_occluded8_avx2(&self.tris, r, active) };
            }
            Bvh::B8(b) if unsafe { coherent(r, active) } => {
                return unsafe { b8_occluded8_avx2(self, b, r, active) };
            }
            _ => {}
        }
        self.occluded8_lanes(r, active)
    }

    /// [`Accel::closest8`] as a loop over the single-ray query.
    #[inline]
    pub(crate) fn closest8_lanes(&self, r: &RayPacket8, active: u8) -> HitPacket8 {
        let mut h = HitPacket8::miss(r);
        let mut m = active;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if let Some((slot, t, b1, b2)) =
                self.closest(r.origin(i), r.dir(i), r.tmin[i], r.tmax[i], r.skip[i])
            {
                h.slot[i] = slot;
                h.t[i] = t;
                h.b1[i] = b1;
                h.b2[i] = b2;
            }
        }
        h
    }

    /// [`Accel::occluded8`] as a loop over the single-ray query.
    #[inline]
    pub(crate) fn occluded8_lanes(&self, r: &RayPacket8, active: u8) -> u8 {
        let mut out = 0u8;
        let mut m = active;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if self.occluded(r.origin(i), r.dir(i), r.tmin[i], r.tmax[i], r.skip[i]) {
                out |= 1 << i;
            }
        }
        out
    }
}

/// One triangle against eight rays ([`Woop8::intersect`]).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Hit8 {
    /// Lanes hitting with `tmin < t < tmax` (the scalar test's `Some`).
    ok: __m256,
    /// Lanes that would hit but for `t == tmax` exactly (a tie with the closest hit so far).
    tie: __m256,
    /// `t`, `b1`, `b2` (meaningful in the `ok` lanes).
    t: __m256,
    b1: __m256,
    b2: __m256,
}

/// Per-lane constants of the watertight test ([`super::WoopRay`]) for eight rays: the axis
/// permutation `k` (lane values 0, 1, 2, the `vpermilps` indices), the permuted origin and
/// the shear.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Woop8 {
    k: [__m256i; 3],
    o: [__m256; 3],
    s: [__m256; 3],
}

#[cfg(target_arch = "x86_64")]
impl Woop8 {
    /// [`super::WoopRay::new`] lane by lane (the same comparisons, so the same permutation,
    /// and the same `1 / d.z`, `d.x · sz`, `d.y · sz`).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn new(r: &RayPacket8) -> Woop8 {
        // SAFETY: the rows are eight aligned floats (`RayPacket8` is 32-byte aligned and its
        // rows are 32 bytes long).
        let ld = |p: &[f32; LANES]| unsafe { _mm256_load_ps(p.as_ptr()) };
        let zero = _mm256_setzero_ps();
        // `d + 0`: −0.0 components become +0.0, as in the single-ray queries.
        let d = [
            _mm256_add_ps(ld(&r.d[0]), zero),
            _mm256_add_ps(ld(&r.d[1]), zero),
            _mm256_add_ps(ld(&r.d[2]), zero),
        ];
        let o = [ld(&r.o[0]), ld(&r.o[1]), ld(&r.o[2])];
        let abs = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff));
        let a = [
            _mm256_and_ps(d[0], abs),
            _mm256_and_ps(d[1], abs),
            _mm256_and_ps(d[2], abs),
        ];
        let x_gt_y = _mm256_cmp_ps::<_CMP_GT_OQ>(a[0], a[1]);
        // `a.x > a.y && a.x > a.z`: x largest, k = (1, 2, 0).
        let cx = _mm256_and_ps(x_gt_y, _mm256_cmp_ps::<_CMP_GT_OQ>(a[0], a[2]));
        // else `a.y > a.z && !(a.x > a.y)`: y largest, k = (2, 0, 1); else k = (0, 1, 2).
        let cy = _mm256_andnot_ps(
            cx,
            _mm256_andnot_ps(x_gt_y, _mm256_cmp_ps::<_CMP_GT_OQ>(a[1], a[2])),
        );
        let sel =
            |x: __m256, y: __m256, z: __m256| _mm256_blendv_ps(_mm256_blendv_ps(z, y, cy), x, cx);
        let seli = |x: i32, y: i32, z: i32| {
            _mm256_castps_si256(sel(
                _mm256_castsi256_ps(_mm256_set1_epi32(x)),
                _mm256_castsi256_ps(_mm256_set1_epi32(y)),
                _mm256_castsi256_ps(_mm256_set1_epi32(z)),
            ))
        };
        let (dx, dy, dz) = (
            sel(d[1], d[2], d[0]),
            sel(d[2], d[0], d[1]),
            sel(d[0], d[1], d[2]),
        );
        let (ox, oy, oz) = (
            sel(o[1], o[2], o[0]),
            sel(o[2], o[0], o[1]),
            sel(o[0], o[1], o[2]),
        );
        let (kx, ky, kz) = (seli(1, 2, 0), seli(2, 0, 1), seli(0, 1, 2));
        // `d.z < 0`: swap x and y (keeps the winding).
        let neg = _mm256_cmp_ps::<_CMP_LT_OQ>(dz, zero);
        let swap =
            |x: __m256, y: __m256| (_mm256_blendv_ps(x, y, neg), _mm256_blendv_ps(y, x, neg));
        let (dx, dy) = swap(dx, dy);
        let (ox, oy) = swap(ox, oy);
        let (kx, ky) = swap(_mm256_castsi256_ps(kx), _mm256_castsi256_ps(ky));
        let sz = _mm256_div_ps(_mm256_set1_ps(1.0), dz);
        Woop8 {
            k: [_mm256_castps_si256(kx), _mm256_castps_si256(ky), kz],
            o: [ox, oy, oz],
            s: [_mm256_mul_ps(dx, sz), _mm256_mul_ps(dy, sz), sz],
        }
    }

    /// The sheared vertex `v` per lane: `(x', y', z')` with `x' = (v[kx] − o.x) − sx (v[kz] −
    /// o.z)`, `y' = (v[ky] − o.y) − sy (v[kz] − o.z)`, `z' = sz (v[kz] − o.z)`, the scalar
    /// test's operations.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn shear(&self, v: Vec3A) -> [__m256; 3] {
        let m: __m128 = v.into();
        let b = _mm256_set_m128(m, m);
        let x = _mm256_permutevar_ps(b, self.k[0]);
        let y = _mm256_permutevar_ps(b, self.k[1]);
        let z = _mm256_permutevar_ps(b, self.k[2]);
        let dz = _mm256_sub_ps(z, self.o[2]);
        [
            _mm256_sub_ps(_mm256_sub_ps(x, self.o[0]), _mm256_mul_ps(self.s[0], dz)),
            _mm256_sub_ps(_mm256_sub_ps(y, self.o[1]), _mm256_mul_ps(self.s[1], dz)),
            _mm256_mul_ps(self.s[2], dz),
        ]
    }

    /// [`super::WoopRay::intersect_soa`] for the lanes of `live` against triangle `v`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn intersect(&self, v: &[Vec3A; 3], tmin: __m256, tmax: __m256, live: __m256) -> Hit8 {
        let [ax, ay, az] = self.shear(v[0]);
        let [bx, by, bz] = self.shear(v[1]);
        let [cx, cy, cz] = self.shear(v[2]);
        let mul = |p, q| _mm256_mul_ps(p, q);
        // u = c.x b.y − c.y b.x, v = a.x c.y − a.y c.x, w = b.x a.y − b.y a.x.
        let u = _mm256_sub_ps(mul(cx, by), mul(cy, bx));
        let vv = _mm256_sub_ps(mul(ax, cy), mul(ay, cx));
        let w = _mm256_sub_ps(mul(bx, ay), mul(by, ax));
        let zero = _mm256_setzero_ps();
        let eq0 = |e| _mm256_cmp_ps::<_CMP_EQ_OQ>(e, zero);
        let on_edge = _mm256_and_ps(live, _mm256_or_ps(_mm256_or_ps(eq0(u), eq0(vv)), eq0(w)));
        let edge_lanes = _mm256_movemask_ps(on_edge) as u32;
        // By value (not through references, which would keep u, v, w in memory).
        let [u, vv, w] = if edge_lanes != 0 {
            edge_f64(edge_lanes, [ax, ay, bx, by, cx, cy], [u, vv, w])
        } else {
            [u, vv, w]
        };
        let lt0 = |e| _mm256_cmp_ps::<_CMP_LT_OQ>(e, zero);
        let gt0 = |e| _mm256_cmp_ps::<_CMP_GT_OQ>(e, zero);
        let some_neg = _mm256_or_ps(_mm256_or_ps(lt0(u), lt0(vv)), lt0(w));
        let some_pos = _mm256_or_ps(_mm256_or_ps(gt0(u), gt0(vv)), gt0(w));
        let det = _mm256_add_ps(_mm256_add_ps(u, vv), w);
        let reject = _mm256_or_ps(_mm256_and_ps(some_neg, some_pos), eq0(det));
        let inv = _mm256_div_ps(_mm256_set1_ps(1.0), det);
        let t = _mm256_mul_ps(
            _mm256_add_ps(_mm256_add_ps(mul(u, az), mul(vv, bz)), mul(w, cz)),
            inv,
        );
        let cand = _mm256_andnot_ps(
            reject,
            _mm256_and_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(t, tmin), live),
        );
        let ok = _mm256_and_ps(cand, _mm256_cmp_ps::<_CMP_LT_OQ>(t, tmax));
        let tie = _mm256_and_ps(cand, _mm256_cmp_ps::<_CMP_EQ_OQ>(t, tmax));
        Hit8 {
            ok,
            tie,
            t,
            b1: mul(vv, inv),
            b2: mul(w, inv),
        }
    }
}

/// The double-precision edge functions of the scalar test for the lanes in `lanes` (bit
/// mask): a lane with a single-precision edge function exactly zero gets all three from the
/// sheared vertices in `f64`, rounded back, as [`super::WoopRay::intersect_soa`] does.
#[cfg(target_arch = "x86_64")]
#[cold]
#[inline(never)]
#[target_feature(enable = "avx2")]
fn edge_f64(lanes: u32, p: [__m256; 6], uvw: [__m256; 3]) -> [__m256; 3] {
    #[repr(C, align(32))]
    struct Rows([[f32; LANES]; 9]);
    let mut r = Rows([[0.0; LANES]; 9]);
    // SAFETY: every row is eight aligned floats.
    unsafe {
        for (row, &x) in r.0.iter_mut().zip(&p) {
            _mm256_store_ps(row.as_mut_ptr(), x);
        }
        _mm256_store_ps(r.0[6].as_mut_ptr(), uvw[0]);
        _mm256_store_ps(r.0[7].as_mut_ptr(), uvw[1]);
        _mm256_store_ps(r.0[8].as_mut_ptr(), uvw[2]);
    }
    #[cfg(test)]
    EDGE_LANES.fetch_add(
        lanes.count_ones() as usize,
        core::sync::atomic::Ordering::Relaxed,
    );
    let mut m = lanes;
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        let g = |k: usize| r.0[k][i] as f64;
        let (ax, ay, bx, by, cx, cy) = (g(0), g(1), g(2), g(3), g(4), g(5));
        r.0[6][i] = (cx * by - cy * bx) as f32;
        r.0[7][i] = (ax * cy - ay * cx) as f32;
        r.0[8][i] = (bx * ay - by * ax) as f32;
    }
    // SAFETY: as above.
    unsafe {
        [
            _mm256_load_ps(r.0[6].as_ptr()),
            _mm256_load_ps(r.0[7].as_ptr()),
            _mm256_load_ps(r.0[8].as_ptr()),
        ]
    }
}

/// Per-lane constants of the 8-wide box test ([`super::BoxRay`] lane by lane): origins and
/// safe reciprocal directions, one register per axis.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct BoxRays8 {
    o: [__m256; 3],
    inv: [__m256; 3],
}

#[cfg(target_arch = "x86_64")]
impl BoxRays8 {
    /// The single-ray `select(|d| > 1e-30, 1 / d, copysign(1e30, d))` lane by lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn new(r: &RayPacket8) -> BoxRays8 {
        // SAFETY: aligned rows of eight floats.
        let ld = |p: &[f32; LANES]| unsafe { _mm256_load_ps(p.as_ptr()) };
        let zero = _mm256_setzero_ps();
        let sign = _mm256_set1_ps(-0.0);
        let inv = |d: &[f32; LANES]| {
            let d = _mm256_add_ps(ld(d), zero);
            let big = _mm256_cmp_ps::<_CMP_GT_OQ>(_mm256_andnot_ps(sign, d), _mm256_set1_ps(1e-30));
            let huge = _mm256_or_ps(_mm256_set1_ps(1e30), _mm256_and_ps(d, sign));
            _mm256_blendv_ps(huge, _mm256_div_ps(_mm256_set1_ps(1.0), d), big)
        };
        BoxRays8 {
            o: [ld(&r.o[0]), ld(&r.o[1]), ld(&r.o[2])],
            inv: [inv(&r.d[0]), inv(&r.d[1]), inv(&r.d[2])],
        }
    }

    /// Child `c` of `n` against the eight rays: entry distances and the mask of lanes whose
    /// ray overlaps the box within `(tmin, tmax)`, the operations of the single-ray 8-wide box
    /// test (`bvh8::BoxRay8::test`) for that child, lane by lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn test(&self, n: &Node8, c: usize, tmin: __m256, tmax: __m256) -> (__m256, u32) {
        let mut near = tmin;
        let mut far = tmax;
        for a in 0..3 {
            let lo = _mm256_set1_ps(n.bounds[a][c]);
            let hi = _mm256_set1_ps(n.bounds[3 + a][c]);
            let t0 = _mm256_mul_ps(_mm256_sub_ps(lo, self.o[a]), self.inv[a]);
            let t1 = _mm256_mul_ps(_mm256_sub_ps(hi, self.o[a]), self.inv[a]);
            near = _mm256_max_ps(near, _mm256_min_ps(t0, t1));
            far = _mm256_min_ps(far, _mm256_max_ps(t0, t1));
        }
        let far = _mm256_mul_ps(far, _mm256_set1_ps(1.0 + 4.0 * f32::EPSILON));
        let hit = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
        (near, hit)
    }
}

/// A traversal stack entry of the packet traversal: a child reference, the lanes that
/// entered its box, their entry distances and the ordering key (the leading lane's entry).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
#[repr(C, align(32))]
struct Entry {
    near: [f32; LANES],
    r: u32,
    mask: u32,
    key: f32,
}

/// First slot and length of the leaf behind reference `r`.
#[inline(always)]
fn leaf_slots(r: u32) -> (usize, usize) {
    let first = ((r & !LEAF) >> LEAF_COUNT_BITS) as usize;
    (first, (r & (LEAF_MAX_COUNT - 1)) as usize + 1)
}

/// Lanes at or below this count in a node's lane mask leave the packet traversal there: each
/// finishes that subtree by a single-ray traversal ([`lane_subtree`]), which is cheaper than
/// testing each child box for all eight lanes on behalf of a few. Measured (instructions per
/// camera / shadow ray, 64 × 32 sphere and 200k-triangle sphere): 2 → 237 / 268 and 321 /
/// 428; 4 → 248 / 273 and 290 / 384; 6 → 251 / 278 and 279 / 368; 7 → 249 / 279 and 275 /
/// 365 (the dense mesh's lanes part a few levels above its leaves).
const SOLO_LANES: u32 = 6;

/// Whether the active lanes' directions lie in one octant (camera rays, shadow rays to one
/// light from nearby points: the lanes visit mostly the same nodes, and the packet traversal
/// pays); else (bounce rays) the packet queries run one single-ray query per lane.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn coherent(r: &RayPacket8, active: u8) -> bool {
    let zero = _mm256_setzero_ps();
    let act = active as i32;
    let mut same = true;
    for a in 0..3 {
        // SAFETY: aligned rows of eight floats. `d + 0`: −0.0 counts as +0.0.
        let d = _mm256_add_ps(unsafe { _mm256_load_ps(r.d[a].as_ptr()) }, zero);
        let neg = _mm256_movemask_ps(d) & act;
        same &= neg == 0 || neg == act;
    }
    same
}

/// The packet's per-lane ray constants stored as rows, for the single-ray traversals of
/// lanes leaving the packet: the watertight test's permutation, permuted origin and shear
/// ([`Woop8`]) and the box test's reciprocal directions ([`BoxRays8`]), each lane's values
/// those of [`WoopRay::new`] and `bvh8::BoxRay8::new` for its ray.
#[cfg(target_arch = "x86_64")]
#[repr(C, align(32))]
struct LaneConsts {
    k: [[i32; LANES]; 3],
    o: [[f32; LANES]; 3],
    s: [[f32; LANES]; 3],
    inv: [[f32; LANES]; 3],
}

#[cfg(target_arch = "x86_64")]
impl LaneConsts {
    #[inline]
    #[target_feature(enable = "avx2")]
    fn new(w: &Woop8, br: &BoxRays8) -> LaneConsts {
        let mut c = LaneConsts {
            k: [[0; LANES]; 3],
            o: [[0.0; LANES]; 3],
            s: [[0.0; LANES]; 3],
            inv: [[0.0; LANES]; 3],
        };
        for a in 0..3 {
            // SAFETY: aligned rows of eight lanes.
            unsafe {
                _mm256_store_si256(c.k[a].as_mut_ptr().cast(), w.k[a]);
                _mm256_store_ps(c.o[a].as_mut_ptr(), w.o[a]);
                _mm256_store_ps(c.s[a].as_mut_ptr(), w.s[a]);
                _mm256_store_ps(c.inv[a].as_mut_ptr(), br.inv[a]);
            }
        }
        c
    }

    /// Lane `i`'s [`WoopRay`].
    #[inline(always)]
    fn woop(&self, i: usize) -> WoopRay {
        WoopRay {
            k: [0, 1, 2].map(|a| self.k[a][i] as usize),
            o: [0, 1, 2].map(|a| Vec4::splat(self.o[a][i])),
            s: [0, 1, 2].map(|a| Vec4::splat(self.s[a][i])),
        }
    }
}

/// One lane's closest hit in the subtree behind reference `root` (the single-ray traversal of
/// `traverse::closest` from there: the same box test, nearest child first, the same leaf
/// test), updating `best = (t, b1, b2, slot)`; true when a triangle met the lane at exactly
/// its closest `t` so far (a tie whose winner may depend on the visiting order).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lane_subtree(
    a: &Accel,
    b: &Bvh8,
    r: &RayPacket8,
    lc: &LaneConsts,
    i: usize,
    root: u32,
    best: &mut (f32, f32, f32, u32),
) -> bool {
    let (tmin, skip) = (r.tmin[i], r.skip[i]);
    let o = [0, 1, 2].map(|ax| _mm256_set1_ps(r.o[ax][i]));
    let iv = [0, 1, 2].map(|ax| _mm256_set1_ps(lc.inv[ax][i]));
    // Built at the first leaf (many subtrees are left without reaching one).
    let mut woop: Option<WoopRay> = None;
    let mut tie = false;
    let mut items = stack_items::<(u32, f32), STACK8>();
    let mut stack = Stack::new(&mut items);
    let mut cur = root;
    loop {
        if cur & LEAF != 0 {
            let (first, count) = leaf_slots(cur);
            let woop = woop.get_or_insert_with(|| lc.woop(i));
            for (k, tri) in a.soa[first..first + count].iter().enumerate() {
                let slot = (first + k) as u32;
                if slot == skip {
                    continue;
                }
                // `t < best` after the test with an open end is the test with `tmax = best`.
                if let Some((t, b1, b2)) = woop.intersect_soa(tri, tmin, f32::INFINITY) {
                    if t < best.0 {
                        *best = (t, b1, b2, slot);
                    } else if t == best.0 {
                        tie = true;
                    }
                }
            }
        } else {
            let n = &b.nodes[cur as usize];
            let mut near = _mm256_set1_ps(tmin);
            let mut far = _mm256_set1_ps(best.0);
            for ax in 0..3 {
                // SAFETY: each row holds eight floats.
                let lo = unsafe { _mm256_loadu_ps(n.bounds[ax].as_ptr()) };
                let hi = unsafe { _mm256_loadu_ps(n.bounds[3 + ax].as_ptr()) };
                let t0 = _mm256_mul_ps(_mm256_sub_ps(lo, o[ax]), iv[ax]);
                let t1 = _mm256_mul_ps(_mm256_sub_ps(hi, o[ax]), iv[ax]);
                near = _mm256_max_ps(near, _mm256_min_ps(t0, t1));
                far = _mm256_min_ps(far, _mm256_max_ps(t0, t1));
            }
            let far = _mm256_mul_ps(far, _mm256_set1_ps(1.0 + 4.0 * f32::EPSILON));
            let mut mask =
                _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32 & n.mask;
            let mut nd = [0.0f32; LANES];
            // SAFETY: `nd` holds eight floats.
            unsafe { _mm256_storeu_ps(nd.as_mut_ptr(), near) };
            if mask != 0 {
                let i0 = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let mut nearest = (n.child[i0], nd[i0]);
                while mask != 0 {
                    let c = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let e = (n.child[c], nd[c]);
                    let pushed = if e.1 < nearest.1 {
                        core::mem::replace(&mut nearest, e)
                    } else {
                        e
                    };
                    stack.push_nearer_on_top(pushed);
                }
                cur = nearest.0;
                continue;
            }
        }
        loop {
            let Some((c, t)) = stack.pop() else {
                return tie;
            };
            if t <= best.0 {
                cur = c;
                break;
            }
        }
    }
}

/// Whether anything other than lane `i`'s `skip` slot lies in its `(tmin, tmax)` within the
/// subtree behind reference `root` (the single-ray any-hit traversal from there).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lane_subtree_occluded(
    a: &Accel,
    b: &Bvh8,
    r: &RayPacket8,
    lc: &LaneConsts,
    i: usize,
    root: u32,
) -> bool {
    let (tmin, tmax, skip) = (r.tmin[i], r.tmax[i], r.skip[i]);
    let o = [0, 1, 2].map(|ax| _mm256_set1_ps(r.o[ax][i]));
    let iv = [0, 1, 2].map(|ax| _mm256_set1_ps(lc.inv[ax][i]));
    let mut woop: Option<WoopRay> = None;
    let mut items = stack_items::<u32, STACK8>();
    let mut stack = Stack::new(&mut items);
    let mut cur = root;
    loop {
        if cur & LEAF != 0 {
            let (first, count) = leaf_slots(cur);
            let woop = woop.get_or_insert_with(|| lc.woop(i));
            for (k, tri) in a.soa[first..first + count].iter().enumerate() {
                if (first + k) as u32 != skip && woop.intersect_soa(tri, tmin, tmax).is_some() {
                    return true;
                }
            }
        } else {
            let n = &b.nodes[cur as usize];
            let mut near = _mm256_set1_ps(tmin);
            let mut far = _mm256_set1_ps(tmax);
            for ax in 0..3 {
                // SAFETY: each row holds eight floats.
                let lo = unsafe { _mm256_loadu_ps(n.bounds[ax].as_ptr()) };
                let hi = unsafe { _mm256_loadu_ps(n.bounds[3 + ax].as_ptr()) };
                let t0 = _mm256_mul_ps(_mm256_sub_ps(lo, o[ax]), iv[ax]);
                let t1 = _mm256_mul_ps(_mm256_sub_ps(hi, o[ax]), iv[ax]);
                near = _mm256_max_ps(near, _mm256_min_ps(t0, t1));
                far = _mm256_min_ps(far, _mm256_max_ps(t0, t1));
            }
            let far = _mm256_mul_ps(far, _mm256_set1_ps(1.0 + 4.0 * f32::EPSILON));
            let mut mask =
                _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32 & n.mask;
            if mask != 0 {
                let i0 = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                while mask != 0 {
                    let c = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    stack.push(n.child[c]);
                }
                cur = n.child[i0];
                continue;
            }
        }
        match stack.pop() {
            Some(c) => cur = c,
            None => return false,
        }
    }
}

/// Closest hits of eight rays by one traversal of the 8-wide BVH: each node's children are
/// tested against all lanes still in the node's lane mask (with each lane's closest hit so far
/// as its `tmax`), children entered by some lane are visited nearest first for the packet's
/// leading lane (the lowest one in the mask), popped entries drop the lanes whose closest hit
/// is now nearer than their entry, and leaves are tested by the 8-lane triangle test. Every
/// lane sees every box and triangle its single-ray traversal would have to see, so its nearest
/// `t` is the same; only the winner among triangles at exactly equal `t` could depend on the
/// order, so lanes that met such a tie are answered again by the single-ray query. Returns
/// the hits and the mask of lanes re-answered.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn b8_closest8_avx2(a: &Accel, b: &Bvh8, r: &RayPacket8, active: u8) -> (HitPacket8, u8) {
    let tris = &a.tris[..];
    let w = Woop8::new(r);
    let br = BoxRays8::new(r);
    // SAFETY (loads and stores): aligned rows of eight lanes.
    let (tmin, mut best, skip) = unsafe {
        (
            _mm256_load_ps(r.tmin.as_ptr()),
            _mm256_load_ps(r.tmax.as_ptr()),
            _mm256_load_si256(r.skip.as_ptr().cast()),
        )
    };
    let (mut b1, mut b2) = (_mm256_setzero_ps(), _mm256_setzero_ps());
    let mut slot = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    let mut ties = 0u32;
    let mut lanes_consts: Option<LaneConsts> = None;
    let mut items = stack_items::<Entry, STACK8>();
    let mut stack = Stack::new(&mut items);
    let (mut cur, mut cur_mask) = (0u32, active as u32);
    'walk: loop {
        if cur_mask.count_ones() <= SOLO_LANES {
            let lc = &*lanes_consts.get_or_insert_with(|| LaneConsts::new(&w, &br));
            let mut st = HitPacket8::miss(r);
            // SAFETY: aligned rows of eight lanes.
            unsafe {
                _mm256_store_ps(st.t.as_mut_ptr(), best);
                _mm256_store_ps(st.b1.as_mut_ptr(), b1);
                _mm256_store_ps(st.b2.as_mut_ptr(), b2);
                _mm256_store_ps(st.slot.as_mut_ptr().cast(), slot);
            }
            let mut m = cur_mask;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                let mut lane = (st.t[i], st.b1[i], st.b2[i], st.slot[i]);
                // SAFETY: AVX2 (this function's requirement).
                if unsafe { lane_subtree(a, b, r, lc, i, cur, &mut lane) } {
                    ties |= 1 << i;
                }
                (st.t[i], st.b1[i], st.b2[i], st.slot[i]) = lane;
            }
            // SAFETY: as above.
            unsafe {
                best = _mm256_load_ps(st.t.as_ptr());
                b1 = _mm256_load_ps(st.b1.as_ptr());
                b2 = _mm256_load_ps(st.b2.as_ptr());
                slot = _mm256_load_ps(st.slot.as_ptr().cast());
            }
        } else if cur & LEAF != 0 {
            let (first, count) = leaf_slots(cur);
            let lanes = lane_mask(cur_mask as u8);
            for (k, v) in tris[first..first + count].iter().enumerate() {
                let sv = _mm256_set1_epi32((first + k) as i32);
                let live =
                    _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(skip, sv)), lanes);
                let h = w.intersect(v, tmin, best, live);
                best = _mm256_blendv_ps(best, h.t, h.ok);
                b1 = _mm256_blendv_ps(b1, h.b1, h.ok);
                b2 = _mm256_blendv_ps(b2, h.b2, h.ok);
                slot = _mm256_blendv_ps(slot, _mm256_castsi256_ps(sv), h.ok);
                ties |= _mm256_movemask_ps(h.tie) as u32;
            }
        } else {
            let n = &b.nodes[cur as usize];
            let lead = cur_mask.trailing_zeros();
            let lead_idx = _mm256_set1_epi32(lead as i32);
            let mut nearest: Option<Entry> = None;
            let mut cm = n.mask;
            while cm != 0 {
                let c = cm.trailing_zeros() as usize;
                cm &= cm - 1;
                let (near, hit) = br.test(n, c, tmin, best);
                let m = hit & cur_mask;
                if m == 0 {
                    continue;
                }
                let key = if m >> lead & 1 != 0 {
                    _mm256_cvtss_f32(_mm256_permutevar8x32_ps(near, lead_idx))
                } else {
                    f32::INFINITY
                };
                let mut e = Entry {
                    near: [0.0; LANES],
                    r: n.child[c],
                    mask: m,
                    key,
                };
                // SAFETY: `near` is eight aligned floats.
                unsafe { _mm256_store_ps(e.near.as_mut_ptr(), near) };
                match &mut nearest {
                    None => nearest = Some(e),
                    Some(best_e) => {
                        let pushed = if e.key < best_e.key {
                            core::mem::replace(best_e, e)
                        } else {
                            e
                        };
                        stack.push_nearer_on_top_by(pushed, |e| e.key);
                    }
                }
            }
            if let Some(e) = nearest {
                cur = e.r;
                cur_mask = e.mask;
                continue;
            }
        }
        loop {
            let Some(e) = stack.pop() else {
                break 'walk;
            };
            // SAFETY: `near` is eight aligned floats.
            let near = unsafe { _mm256_load_ps(e.near.as_ptr()) };
            let m = e.mask & _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, best)) as u32;
            if m != 0 {
                cur = e.r;
                cur_mask = m;
                break;
            }
        }
    }
    let mut h = HitPacket8::miss(r);
    // SAFETY: aligned rows of eight lanes.
    unsafe {
        _mm256_store_ps(h.t.as_mut_ptr(), best);
        _mm256_store_ps(h.b1.as_mut_ptr(), b1);
        _mm256_store_ps(h.b2.as_mut_ptr(), b2);
        _mm256_store_ps(h.slot.as_mut_ptr().cast(), slot);
    }
    let ties = ties as u8 & active;
    let mut m = ties;
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        let s = a.closest(r.origin(i), r.dir(i), r.tmin[i], r.tmax[i], r.skip[i]);
        let (sl, t, u, v) = s.unwrap_or((u32::MAX, r.tmax[i], 0.0, 0.0));
        (h.slot[i], h.t[i], h.b1[i], h.b2[i]) = (sl, t, u, v);
    }
    (h, ties)
}

/// Any-hit answers of eight rays by one traversal of the 8-wide BVH: children visited in
/// order for the lanes still open (not yet occluded) that entered them, lanes closing at their
/// first hit, the walk ending when all are closed.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn b8_occluded8_avx2(a: &Accel, b: &Bvh8, r: &RayPacket8, active: u8) -> u8 {
    let tris = &a.tris[..];
    let w = Woop8::new(r);
    let br = BoxRays8::new(r);
    // SAFETY: aligned rows of eight lanes.
    let (tmin, tmax, skip) = unsafe {
        (
            _mm256_load_ps(r.tmin.as_ptr()),
            _mm256_load_ps(r.tmax.as_ptr()),
            _mm256_load_si256(r.skip.as_ptr().cast()),
        )
    };
    let mut open = active as u32;
    let mut lanes_consts: Option<LaneConsts> = None;
    let mut items = stack_items::<(u32, u32), STACK8>();
    let mut stack = Stack::new(&mut items);
    let (mut cur, mut cur_mask) = (0u32, open);
    loop {
        if cur_mask.count_ones() <= SOLO_LANES {
            let lc = &*lanes_consts.get_or_insert_with(|| LaneConsts::new(&w, &br));
            let mut m = cur_mask;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                // SAFETY: AVX2 (this function's requirement).
                if unsafe { lane_subtree_occluded(a, b, r, lc, i, cur) } {
                    open &= !(1 << i);
                }
            }
            if open == 0 {
                return active;
            }
        } else if cur & LEAF != 0 {
            let (first, count) = leaf_slots(cur);
            for (k, v) in tris[first..first + count].iter().enumerate() {
                let sv = _mm256_set1_epi32((first + k) as i32);
                let lanes = lane_mask((cur_mask & open) as u8);
                let live =
                    _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(skip, sv)), lanes);
                open &= !(_mm256_movemask_ps(w.intersect(v, tmin, tmax, live).ok) as u32);
                if open == 0 {
                    return active;
                }
            }
        } else {
            let n = &b.nodes[cur as usize];
            let mut first: Option<(u32, u32)> = None;
            let mut cm = n.mask;
            while cm != 0 {
                let c = cm.trailing_zeros() as usize;
                cm &= cm - 1;
                let m = br.test(n, c, tmin, tmax).1 & cur_mask & open;
                if m == 0 {
                    continue;
                }
                if first.is_none() {
                    first = Some((n.child[c], m));
                } else {
                    stack.push((n.child[c], m));
                }
            }
            if let Some((c, m)) = first {
                (cur, cur_mask) = (c, m);
                continue;
            }
        }
        loop {
            let Some((c, m)) = stack.pop() else {
                return active & !(open as u8);
            };
            if m & open != 0 {
                (cur, cur_mask) = (c, m & open);
                break;
            }
        }
    }
}

/// Lanes that took the double-precision edge decision (tests check that it is reached).
#[cfg(test)]
static EDGE_LANES: core::sync::atomic::AtomicUsize = core::sync::atomic::AtomicUsize::new(0);

/// Lane mask (all ones / zeros per lane) of the bits of `active`.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
fn lane_mask(active: u8) -> __m256 {
    let bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    let m = _mm256_and_si256(_mm256_set1_epi32(active as i32), bits);
    _mm256_castsi256_ps(_mm256_cmpeq_epi32(m, bits))
}

/// The flat list's closest hits for eight rays: every triangle in slot order against all
/// lanes, each lane keeping its nearest hit so far as its `tmax` (the single-ray loop's order,
/// so the same winner at equal `t`).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn flat_closest8_avx2(tris: &[[Vec3A; 3]], r: &RayPacket8, active: u8) -> HitPacket8 {
    let w = Woop8::new(r);
    // SAFETY (loads and stores): the packets' rows are eight 32-byte aligned lanes.
    let (tmin, mut best, skip) = unsafe {
        (
            _mm256_load_ps(r.tmin.as_ptr()),
            _mm256_load_ps(r.tmax.as_ptr()),
            _mm256_load_si256(r.skip.as_ptr().cast()),
        )
    };
    let act = lane_mask(active);
    let (mut b1, mut b2) = (_mm256_setzero_ps(), _mm256_setzero_ps());
    let mut slot = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    for (s, v) in tris.iter().enumerate() {
        let sv = _mm256_set1_epi32(s as i32);
        let live = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(skip, sv)), act);
        let h = w.intersect(v, tmin, best, live);
        best = _mm256_blendv_ps(best, h.t, h.ok);
        b1 = _mm256_blendv_ps(b1, h.b1, h.ok);
        b2 = _mm256_blendv_ps(b2, h.b2, h.ok);
        slot = _mm256_blendv_ps(slot, _mm256_castsi256_ps(sv), h.ok);
    }
    let mut h = HitPacket8::miss(r);
    unsafe {
        _mm256_store_ps(h.t.as_mut_ptr(), best);
        _mm256_store_ps(h.b1.as_mut_ptr(), b1);
        _mm256_store_ps(h.b2.as_mut_ptr(), b2);
        _mm256_store_ps(h.slot.as_mut_ptr().cast(), slot);
    }
    h
}

/// The flat list's any-hit answers for eight rays: triangles in slot order, lanes dropping
/// out at their first hit, the loop ending when every active lane has one.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn flat_occluded8_avx2(tris: &[[Vec3A; 3]], r: &RayPacket8, active: u8) -> u8 {
    let w = Woop8::new(r);
    // SAFETY: the packet's rows are eight 32-byte aligned lanes.
    let (tmin, tmax, skip) = unsafe {
        (
            _mm256_load_ps(r.tmin.as_ptr()),
            _mm256_load_ps(r.tmax.as_ptr()),
            _mm256_load_si256(r.skip.as_ptr().cast()),
        )
    };
    let mut open = lane_mask(active);
    let mut hit = 0u32;
    for (s, v) in tris.iter().enumerate() {
        let sv = _mm256_set1_epi32(s as i32);
        let live = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(skip, sv)), open);
        let ok = w.intersect(v, tmin, tmax, live).ok;
        hit |= _mm256_movemask_ps(ok) as u32;
        if hit == active as u32 {
            break;
        }
        open = _mm256_andnot_ps(ok, open);
    }
    hit as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{BvhKind, WoopRay, has_avx2};
    use crate::mesh::Mesh;
    use glam::Vec3A;
    use woven_core::testing::Pcg32;

    fn mesh_tris(m: &Mesh, offset: Vec3) -> Vec<[Vec3A; 3]> {
        m.indices
            .iter()
            .map(|i| i.map(|k| Vec3A::from(m.positions[k as usize] + offset)))
            .collect()
    }

    /// A sphere of `nu × nv` segments above an 8 × 8 floor quad (the Mitsuba cross-check's
    /// conductor and 200k-triangle scenes).
    fn sphere_on_floor(nu: u32, nv: u32) -> Vec<[Vec3A; 3]> {
        let mut t = mesh_tris(
            &Mesh::sphere(1.0, nu, nv).unwrap(),
            Vec3::new(0.0, 0.0, 1.0),
        );
        t.extend(mesh_tris(
            &Mesh::rectangle(8.0, 8.0, 1, 1).unwrap(),
            Vec3::ZERO,
        ));
        t
    }

    fn random_tris(rng: &mut Pcg32, n: usize) -> Vec<[Vec3A; 3]> {
        (0..n)
            .map(|_| {
                let c = Vec3A::new(
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                    rng.range(-2.0, 2.0),
                );
                [0; 3].map(|_| {
                    c + Vec3A::new(
                        rng.range(-0.4, 0.4),
                        rng.range(-0.4, 0.4),
                        rng.range(-0.4, 0.4),
                    )
                })
            })
            .collect()
    }

    type Bits = Option<(u32, u32, u32, u32)>;

    fn bits(h: Option<(u32, f32, f32, f32)>) -> Bits {
        h.map(|(s, t, b1, b2)| (s, t.to_bits(), b1.to_bits(), b2.to_bits()))
    }

    /// Checks both packet queries against the single-ray ones lane by lane (bits of slot, `t`,
    /// barycentrics; the miss convention of [`HitPacket8`]); returns the number of lanes hit.
    fn check(a: &Accel, r: &RayPacket8, active: u8, what: &str, st: &mut Stats) -> usize {
        let h = a.closest8(r, active);
        let (h2, ties) = a.closest8_ties(r, active);
        let raw = |h: &HitPacket8| (h.slot, [h.t, h.b1, h.b2].map(|row| row.map(f32::to_bits)));
        assert_eq!(raw(&h), raw(&h2));
        st.ties += ties.count_ones() as usize;
        #[cfg(target_arch = "x86_64")]
        if matches!(a.bvh, Bvh::B8(_)) && active != 0 && unsafe { coherent(r, active) } {
            st.packet_walks += 1;
        }
        let occ = a.occluded8(r, active);
        let mut hits = 0;
        for i in 0..LANES {
            if active >> i & 1 == 0 {
                assert_eq!(h.slot[i], u32::MAX, "{what}: inactive lane {i} hit");
                assert_eq!(occ >> i & 1, 0, "{what}: inactive lane {i} occluded");
                continue;
            }
            let (o, d) = (r.origin(i), r.dir(i));
            let s = a.closest(o, d, r.tmin[i], r.tmax[i], r.skip[i]);
            assert_eq!(
                bits(h.lane(i)),
                bits(s),
                "{what}: lane {i} o {o} d {d} tmin {} tmax {} skip {}",
                r.tmin[i],
                r.tmax[i],
                r.skip[i]
            );
            if s.is_none() {
                assert_eq!(h.t[i].to_bits(), r.tmax[i].to_bits());
                assert_eq!((h.b1[i], h.b2[i]), (0.0, 0.0));
            }
            let so = a.occluded(o, d, r.tmin[i], r.tmax[i], r.skip[i]);
            assert_eq!(occ >> i & 1 == 1, so, "{what}: shadow lane {i} o {o} d {d}");
            hits += s.is_some() as usize;
        }
        hits
    }

    /// Counts over the packets of [`exercise`].
    #[derive(Default, Debug)]
    struct Stats {
        /// Active lanes.
        lanes: usize,
        /// Active lanes with a hit.
        hits: usize,
        /// Packets the 8-wide BVH answered by its packet traversal.
        packet_walks: usize,
        /// Lanes re-answered by the single-ray query after a tie.
        ties: usize,
    }

    /// Rays of every kind the renderer casts, plus edge cases, eight at a time.
    fn exercise(a: &Accel, rng: &mut Pcg32, packets: usize, eye: Vec3, light: Vec3) -> Stats {
        let mut st = Stats::default();
        let n = a.tris.len() as u32;
        let target = Vec3::new(0.0, 0.0, 0.8);
        for p in 0..packets {
            let mut r = RayPacket8::default();
            let mode = p % 8;
            // A camera packet: eight neighbouring pixels around a random image point.
            let centre = target
                + Vec3::new(
                    rng.range(-2.5, 2.5),
                    rng.range(-2.5, 2.5),
                    rng.range(-1.5, 1.5),
                );
            let pixel = 0.004 * (centre - eye).length();
            let base = (rng.next_u32() % n) as usize;
            let shared = Vec3::from(a.tris[base][0]) + rng.sphere() * 3.0;
            let axis = (rng.next_u32() % 3) as usize;
            let mut axis_dir = Vec3::ZERO * -1.0;
            axis_dir[axis] = if rng.f32() < 0.5 { -1.0 } else { 1.0 };
            for i in 0..LANES {
                let tmax = if rng.f32() < 0.3 {
                    rng.range(0.5, 8.0)
                } else {
                    f32::INFINITY
                };
                let (o, d, tmin, tmax, skip) = match mode {
                    // Coherent camera rays through a 4 × 2 block of pixels.
                    0 | 1 => {
                        let q = centre + Vec3::new((i % 4) as f32, (i / 4) as f32, 0.0) * pixel;
                        (eye, (q - eye).normalize(), 0.0, tmax, u32::MAX)
                    }
                    // Incoherent rays: random origins and directions.
                    2 => (rng.sphere() * 4.0, rng.sphere(), 0.0, tmax, u32::MAX),
                    // From the hit of a camera ray: shadow rays to the light (mode 3) and
                    // bounce rays (mode 4), skipping the slot they leave.
                    3 | 4 => {
                        let q = centre + Vec3::new((i % 4) as f32, (i / 4) as f32, 0.0) * pixel;
                        let d0 = (q - eye).normalize();
                        match a.closest(eye, d0, 0.0, f32::INFINITY, u32::MAX) {
                            Some((slot, t, ..)) => {
                                let x = eye + d0 * t;
                                if mode == 3 {
                                    let l = light - x;
                                    let dist = l.length();
                                    (x, l / dist, 0.0, dist * (1.0 - 1e-5), slot)
                                } else {
                                    (x, rng.sphere(), 1e-5, f32::INFINITY, slot)
                                }
                            }
                            None => (eye, d0, 0.0, tmax, u32::MAX),
                        }
                    }
                    // Through vertices and edge midpoints of triangles near a random one
                    // (nearby slots), exactly, from one origin per packet.
                    5 => {
                        let k = (base + (rng.next_u32() % 64) as usize).min(n as usize - 1);
                        let tri = a.tris[k];
                        let j = (rng.next_u32() % 3) as usize;
                        let v = if rng.f32() < 0.5 {
                            tri[j]
                        } else {
                            (tri[j] + tri[(j + 1) % 3]) * 0.5
                        };
                        (shared, Vec3::from(v) - shared, 0.0, tmax, u32::MAX)
                    }
                    // One axis-aligned direction per packet (zero and −0.0 components)
                    // through vertex coordinates of nearby triangles.
                    6 => {
                        let k = (base + (rng.next_u32() % 64) as usize).min(n as usize - 1);
                        let v = Vec3::from(a.tris[k][(rng.next_u32() % 3) as usize]);
                        let mut o = v - axis_dir * 5.0;
                        if rng.f32() < 0.5 {
                            // Off the vertex across the direction.
                            o[(axis + 1) % 3] += rng.range(-0.1, 0.1);
                        }
                        (o, axis_dir, 0.0, tmax, u32::MAX)
                    }
                    // One zero direction component, unnormalised, random skip.
                    _ => {
                        let mut d = (target - rng.sphere() * 4.0) * rng.range(0.1, 3.0);
                        d[(rng.next_u32() % 3) as usize] = 0.0;
                        let o = target - d * 2.0;
                        (o, d, 0.0, tmax, rng.next_u32() % n)
                    }
                };
                r.set(i, o, d, tmin, tmax, skip);
            }
            let active = match p % 5 {
                0 => rng.next_u32() as u8,
                _ => 0xff,
            };
            // Inactive lanes hold garbage.
            for i in 0..LANES {
                if active >> i & 1 == 0 && p % 2 == 0 {
                    r.set(i, Vec3::NAN, Vec3::NAN, f32::NAN, f32::NAN, 0);
                }
            }
            st.lanes += active.count_ones() as usize;
            st.hits += check(a, &r, active, &format!("packet {p} mode {mode}"), &mut st);
        }
        st
    }

    const KINDS: [BvhKind; 4] = [BvhKind::Bvh8, BvhKind::Bvh4, BvhKind::CwBvh, BvhKind::Bvh2];

    /// The flat list (the Mitsuba quads, a 2 × 2 grid of 8 triangles and a 300-triangle list
    /// forced flat) answers eight rays bit for bit like the single-ray queries, through the
    /// AVX2 kernel on AVX2 CPUs (the double-precision edge decision reached, too).
    #[test]
    fn flat_list_packets_match_single_rays_bit_for_bit() {
        let mut rng = Pcg32::new(3, 11);
        let quad = mesh_tris(&Mesh::rectangle(4.0, 4.0, 1, 1).unwrap(), Vec3::ZERO);
        let grid = mesh_tris(&Mesh::rectangle(2.0, 2.0, 2, 2).unwrap(), Vec3::ZERO);
        let cloud = random_tris(&mut rng, 300);
        for (tris, flat_max, packets) in [(&quad, 8, 6000), (&grid, 8, 4000), (&cloud, 300, 600)] {
            let a = Accel::build_with(tris, BvhKind::default(), flat_max);
            assert!(matches!(a.bvh, Bvh::Flat { avx2 } if avx2 == has_avx2()));
            let edges = EDGE_LANES.load(core::sync::atomic::Ordering::Relaxed);
            let st = exercise(
                &a,
                &mut rng,
                packets,
                Vec3::new(0.0, -4.0, 3.0),
                Vec3::new(2.0, -2.0, 4.0),
            );
            assert!(st.hits > st.lanes / 5, "{st:?}");
            if has_avx2() && tris.len() <= 8 {
                let e = EDGE_LANES.load(core::sync::atomic::Ordering::Relaxed) - edges;
                assert!(e > 10, "double-precision edge decision reached {e} times");
            }
        }
    }

    /// The per-triangle kernel alone: the AVX2 test of eight rays against one triangle gives
    /// the mask and `(t, b1, b2)` bits of [`WoopRay::intersect_soa`] per lane, on random
    /// triangles with rays through their vertices and edges (zero edge functions).
    #[test]
    fn packet_triangle_test_matches_the_scalar_test() {
        if !has_avx2() {
            return;
        }
        let mut rng = Pcg32::new(17, 2);
        let (mut hits, mut n) = (0, 0);
        for k in 0..20000 {
            let mut tri = if k % 2 == 0 {
                random_tris(&mut rng, 1)[0]
            } else {
                // Grid-aligned (exactly representable) vertices.
                [0; 3].map(|_| {
                    Vec3A::new(
                        (rng.range(-4.0, 4.0)).round() * 0.25,
                        (rng.range(-4.0, 4.0)).round() * 0.25,
                        (rng.range(-4.0, 4.0)).round() * 0.25,
                    )
                })
            };
            // Degenerate triangles (collinear or repeated vertices), infinite and NaN
            // coordinates.
            match k % 16 {
                3 => tri[2] = tri[0] + (tri[1] - tri[0]) * 0.5,
                5 => tri[1] = tri[0],
                7 => tri[k / 16 % 3].x = f32::INFINITY,
                9 => tri[k / 16 % 3].z = f32::NAN,
                _ => {}
            }
            let mut r = RayPacket8::default();
            for i in 0..LANES {
                let aim = match i % 4 {
                    0 => tri[i % 3],
                    1 => (tri[0] + tri[1]) * 0.5,
                    2 => (tri[0] + tri[1] + tri[2]) / 3.0,
                    _ => tri[0] + Vec3A::from(rng.sphere()) * 0.3,
                };
                let o = Vec3::from(aim) + rng.sphere() * 2.0;
                let mut d = Vec3::from(aim) - o;
                if k % 7 == 0 {
                    d[i % 3] = 0.0;
                }
                let tmax = if i % 3 == 0 { 1.5 } else { f32::INFINITY };
                r.set(i, o, d, if i == 5 { 0.9 } else { 0.0 }, tmax, u32::MAX);
            }
            // SAFETY: AVX2 checked above.
            let (ok, t, b1, b2) = unsafe {
                let w = Woop8::new(&r);
                let tmin = _mm256_load_ps(r.tmin.as_ptr());
                let tmax = _mm256_load_ps(r.tmax.as_ptr());
                let h = w.intersect(&tri, tmin, tmax, lane_mask(0xff));
                let (ok, t, b1, b2) = (h.ok, h.t, h.b1, h.b2);
                let st = |x: __m256| {
                    let mut a = [0.0f32; LANES];
                    _mm256_storeu_ps(a.as_mut_ptr(), x);
                    a
                };
                (_mm256_movemask_ps(ok), st(t), st(b1), st(b2))
            };
            let soa = super::super::SoaTri::new(&tri);
            // SAFETY: AVX2 checked above.
            let lc = unsafe { LaneConsts::new(&Woop8::new(&r), &BoxRays8::new(&r)) };
            for i in 0..LANES {
                let dir = Vec3A::from(r.dir(i)) + Vec3A::ZERO;
                let w = WoopRay::new(Vec3A::from(r.origin(i)), dir);
                // The lane's constants are the single-ray ones, bit for bit.
                let lw = lc.woop(i);
                let vb = |v: &[Vec4; 3]| v.map(|x| x.to_array().map(f32::to_bits));
                assert_eq!((lw.k, vb(&lw.o), vb(&lw.s)), (w.k, vb(&w.o), vb(&w.s)));
                let inv = Vec3A::select(
                    dir.abs().cmpgt(Vec3A::splat(1e-30)),
                    Vec3A::ONE / dir,
                    Vec3A::splat(1e30).copysign(dir),
                );
                let li = Vec3A::new(lc.inv[0][i], lc.inv[1][i], lc.inv[2][i]);
                assert_eq!(
                    li.to_array().map(f32::to_bits),
                    inv.to_array().map(f32::to_bits)
                );
                let s = w.intersect_soa(&soa, r.tmin[i], r.tmax[i]);
                let p = (ok >> i & 1 == 1).then_some((t[i], b1[i], b2[i]));
                let b = |h: Option<(f32, f32, f32)>| h.map(|(t, u, v)| [t, u, v].map(f32::to_bits));
                assert_eq!(b(p), b(s), "triangle {k} lane {i}");
                hits += s.is_some() as usize;
                n += 1;
            }
        }
        assert!(hits > n / 3, "{hits} of {n}");
    }

    /// A small scene (a 64 × 32 sphere on a floor, as the cross-check's conductor scene) and
    /// a dense one (a 317 × 317 sphere, 200k triangles, on a floor): every layout's packet
    /// queries match its single-ray queries bit for bit.
    #[test]
    fn bvh_packets_match_single_rays_bit_for_bit() {
        let mut rng = Pcg32::new(8, 5);
        let eye = Vec3::new(0.0, -5.0, 2.5);
        let light = Vec3::new(2.0, -2.0, 4.0);
        let small = sphere_on_floor(64, 32);
        let dense = sphere_on_floor(317, 317);
        assert!(dense.len() > 200_000);
        let cases = KINDS
            .iter()
            .map(|&k| (&small, k, 4000))
            .chain([(&dense, BvhKind::Bvh8, 4000), (&dense, BvhKind::Bvh4, 1000)]);
        for (tris, kind, packets) in cases {
            let a = Accel::build(tris, kind);
            let st = exercise(&a, &mut rng, packets, eye, light);
            assert!(st.hits > st.lanes / 3, "{kind:?}: {st:?}");
            if matches!(a.bvh, Bvh::B8(_)) {
                // Most of the ray kinds are coherent packets (camera, shadow, edge, axis).
                assert!(st.packet_walks > packets / 3, "{kind:?}: {st:?}");
            }
            eprintln!("{} triangles, {kind:?}: {st:?}", tris.len());
        }
    }
}
