//! A node of the BVH: the boxes of up to eight children, tested against a ray all at once.

use glam::{Vec3A, Vec4};

/// A node: the boxes of up to eight children in SoA form (`bounds[axis]` holds the children's
/// minima along `axis`, `bounds[3 + axis]` their maxima; unused lanes hold empty boxes), and per
/// child a reference ([`super::child`]): an inner node's index or a leaf. Two cache lines of
/// boxes, then the references.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Node {
    pub(super) bounds: [[f32; 8]; 6],
    pub(super) child: [u32; 8],
    /// Lanes `0..n` are children.
    pub(super) mask: u32,
}

impl Node {
    /// A node without children.
    pub(super) const EMPTY: Node = Node {
        bounds: [
            [f32::INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::NEG_INFINITY; 8],
            [f32::NEG_INFINITY; 8],
        ],
        child: [0; 8],
        mask: 0,
    };
}

/// A ray's test against the boxes of a node.
pub(super) trait NodeTest {
    /// The per-ray constants of the test.
    fn new(o: Vec3A, d: Vec3A) -> Self;
    /// Entry distances of the node's eight child boxes and the mask of those overlapping
    /// `(tmin, tmax)`.
    fn test(&self, n: &Node, tmin: f32, tmax: f32) -> ([f32; 8], u32);
}

/// The safe reciprocal of a direction: a finite huge value for zero components, so that
/// `(lo − o) · inv` stays ±huge or 0, never NaN (boxes are padded, so a ray in a box face plane
/// cannot reach its triangle).
#[inline(always)]
fn safe_inverse(d: Vec3A) -> Vec3A {
    Vec3A::select(
        d.abs().cmpgt(Vec3A::splat(1e-30)),
        Vec3A::ONE / d,
        Vec3A::splat(1e30).copysign(d),
    )
}

/// Per-ray constants of the box test: origin and (safe) reciprocal direction per axis, splatted
/// over four lanes.
#[derive(Clone, Copy)]
pub(super) struct NodeRay {
    o: [Vec4; 3],
    inv: [Vec4; 3],
}

impl NodeTest for NodeRay {
    #[inline(always)]
    fn new(o: Vec3A, d: Vec3A) -> NodeRay {
        let inv = safe_inverse(d);
        NodeRay {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
        }
    }

    /// Entry distances of the node's eight child boxes and the mask of those overlapping
    /// `(tmin, tmax)`: the slab test, four lanes at a time, with the exit distance widened by a
    /// few ulps so that rounding cannot reject a box the ray touches (Ize 2013).
    #[inline(always)]
    fn test(&self, n: &Node, tmin: f32, tmax: f32) -> ([f32; 8], u32) {
        let half = |h: usize| {
            let mut near = Vec4::splat(tmin);
            let mut far = Vec4::splat(tmax);
            for a in 0..3 {
                let lo = Vec4::from_slice(&n.bounds[a][4 * h..4 * h + 4]);
                let hi = Vec4::from_slice(&n.bounds[3 + a][4 * h..4 * h + 4]);
                let t0 = (lo - self.o[a]) * self.inv[a];
                let t1 = (hi - self.o[a]) * self.inv[a];
                near = near.max(t0.min(t1));
                far = far.min(t0.max(t1));
            }
            let far = far * Vec4::splat(1.0 + 4.0 * f32::EPSILON);
            (near, near.cmple(far).bitmask())
        };
        let (near0, hit0) = half(0);
        let (near1, hit1) = half(1);
        let mut near = [0.0f32; 8];
        near0.write_to_slice(&mut near[..4]);
        near1.write_to_slice(&mut near[4..]);
        (near, (hit0 | hit1 << 4) & n.mask)
    }
}

/// [`NodeRay`] in 256-bit registers: the same operations lane for lane (so the same bits), all
/// eight boxes at once. Used only inside functions compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(super) struct NodeRay8 {
    o: [core::arch::x86_64::__m256; 3],
    inv: [core::arch::x86_64::__m256; 3],
}

#[cfg(target_arch = "x86_64")]
impl NodeTest for NodeRay8 {
    #[inline(always)]
    fn new(o: Vec3A, d: Vec3A) -> NodeRay8 {
        use core::arch::x86_64::_mm256_set1_ps;
        let inv = safe_inverse(d);
        // SAFETY: only called from functions compiled with AVX2 (see the type's docs).
        unsafe {
            NodeRay8 {
                o: [
                    _mm256_set1_ps(o.x),
                    _mm256_set1_ps(o.y),
                    _mm256_set1_ps(o.z),
                ],
                inv: [
                    _mm256_set1_ps(inv.x),
                    _mm256_set1_ps(inv.y),
                    _mm256_set1_ps(inv.z),
                ],
            }
        }
    }

    #[inline(always)]
    fn test(&self, n: &Node, tmin: f32, tmax: f32) -> ([f32; 8], u32) {
        use core::arch::x86_64::*;
        // SAFETY: only called from functions compiled with AVX2; each bounds row holds eight
        // floats (unaligned loads), `near` eight floats.
        unsafe {
            let mut near = _mm256_set1_ps(tmin);
            let mut far = _mm256_set1_ps(tmax);
            for a in 0..3 {
                let lo = _mm256_loadu_ps(n.bounds[a].as_ptr());
                let hi = _mm256_loadu_ps(n.bounds[3 + a].as_ptr());
                let t0 = _mm256_mul_ps(_mm256_sub_ps(lo, self.o[a]), self.inv[a]);
                let t1 = _mm256_mul_ps(_mm256_sub_ps(hi, self.o[a]), self.inv[a]);
                // `minps`/`maxps` with glam's operand order.
                near = _mm256_max_ps(near, _mm256_min_ps(t0, t1));
                far = _mm256_min_ps(far, _mm256_max_ps(t0, t1));
            }
            let far = _mm256_mul_ps(far, _mm256_set1_ps(1.0 + 4.0 * f32::EPSILON));
            let hit = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
            let mut out = [0.0f32; 8];
            _mm256_storeu_ps(out.as_mut_ptr(), near);
            (out, hit & n.mask)
        }
    }
}
