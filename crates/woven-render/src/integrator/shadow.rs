//! Shadow rays: transmittance towards a light and the woven inter-yarn shadow factor.

use glam::Vec3;

use super::state::{Counters, PathOptions};
use crate::bsdf::HitBsdf;
use crate::hit::SurfaceHit;
use crate::material::BsdfAtHit;
use crate::scene::Scene;

/// Offset a point off the surface along the geometric normal, to the side of `dir`.
#[inline]
pub(crate) fn offset(p: Vec3, ng: Vec3, dir: Vec3, eps: f32) -> Vec3 {
    // `p − ng ε` is `p + ng (−ε)` exactly (IEEE negation is exact): one expression, no
    // second copy of the arithmetic.
    let e = if ng.dot(dir) >= 0.0 { eps } else { -eps };
    p + ng * e
}

/// Transmittance from `p` along `dir` over `dist` (0 when blocked by an opaque surface).
#[inline(always)]
pub(crate) fn transmittance(
    scene: &Scene,
    p: Vec3,
    dir: Vec3,
    dist: f32,
    skip: u32,
    opts: &PathOptions,
    counters: &mut Counters,
) -> Vec3 {
    let tmax = if dist.is_finite() {
        dist * (1.0 - 1e-4)
    } else {
        f32::INFINITY
    };
    counters.shadow_rays += 1;
    if !scene.shadow_walk {
        return if scene.accel.occluded(p, dir, 0.0, tmax, skip) {
            Vec3::ZERO
        } else {
            Vec3::ONE
        };
    }
    let mut tr = Vec3::ONE;
    let (mut o, mut remaining, mut skip) = (p, tmax, skip);
    for _ in 0..=opts.max_null_events {
        let Some(h) = scene.intersect(o, dir, 0.0, remaining, skip) else {
            return tr;
        };
        let m = &scene.materials[h.material as usize];
        tr *= m.shadow_transmission(&h.ctx, dir);
        if tr.max_element() <= 0.0 {
            return Vec3::ZERO;
        }
        o = h.ctx.position;
        remaining -= h.ctx.t;
        skip = h.slot;
        if remaining <= 0.0 {
            return tr;
        }
    }
    // Too many surfaces: treat as blocked (consistent with the camera path's null cap).
    Vec3::ZERO
}

/// Per-vertex cache of the woven flat shadow test's light-independent part
/// ([`woven_core::WovenMaterial::shadow_query`]): `None` until first used.
pub(super) type ShadowCache = Option<Option<woven_core::ShadowQuery>>;

/// The vertex's reflection shadow factor for the world direction `wi` (docs/model.md §8, paper
/// §6.3). On a
/// planar cloth mesh the woven test uses its flat approximation; on a curved one its second
/// lookup is traced: from the yarn point `P_Y` below (or above) the mesh along `±wi` to the
/// fabric mesh itself, then the light-side parallax at that mesh point. `wo_l` is the vertex's
/// `ctx.wo` in the local shading frame (computed once per vertex by the caller); `cache` holds
/// the flat test's light-independent part, built on first use and shared by the light sample
/// and the BSDF-sampled direction of the vertex.
/// Called only at woven vertices.
#[inline(never)]
pub(super) fn woven_shadow_factor(
    scene: &Scene,
    bh: &BsdfAtHit<'_>,
    hit: &SurfaceHit,
    wo_l: Vec3,
    wi: Vec3,
    cache: &mut ShadowCache,
) -> f32 {
    let (HitBsdf::Woven(y), Some((m, p))) = (&bh.bsdf, &bh.woven) else {
        return 1.0;
    };
    let ctx = &hit.ctx;
    let wi_l = bh.frame.to_local(wi);
    let mut flat = || {
        m.shadow_with(
            cache.get_or_insert_with(|| m.shadow_query(y, p, wo_l)),
            wi_l,
        )
    };
    if scene.instances[ctx.instance as usize].planar {
        return flat();
    }
    // Shadowing off, or the light behind the cloth: lit, no trace.
    let Some(ray) = m.shadow_ray(y, p, wo_l, wi_l) else {
        return 1.0;
    };
    let p_y = ctx.position + bh.frame.to_world(ray.offset);
    let dir = if ray.towards_light { wi } else { -wi };
    match scene.intersect(p_y, dir, 0.0, ray.reach, u32::MAX) {
        Some(h2) if h2.ctx.instance == ctx.instance => {
            let c2 = &h2.ctx;
            m.shadow_from(y, &c2.mesh_point(), c2.frame.to_local(wi))
        }
        // The fabric mesh is not where the yarn geometry says (a fold, an edge): flat test.
        _ => flat(),
    }
}
