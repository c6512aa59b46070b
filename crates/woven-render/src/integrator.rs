//! Unidirectional path tracing with next-event estimation and multiple importance sampling
//! (power heuristic), Russian roulette, null events (capped) and shadow rays that pass null
//! surfaces.

use glam::Vec3;
use woven_core::Bsdf;
use woven_core::sampling::power_heuristic;

use crate::bsdf::HitBsdf;
use crate::light::SceneLight;
use crate::material::{BsdfAtHit, Material, SurfaceEvent};
use crate::sampler::Sampler;
use crate::scene::Scene;
use crate::scene::SurfaceHit;
use woven_core::weave::mapping::MeshPoint;

/// Per-path options (copied from the render settings).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PathOptions {
    pub max_depth: u32,
    pub max_null_events: u32,
    pub rr_depth: u32,
    pub bsdf_only: bool,
}

/// What the camera ray saw at its first non-null surface (for the AOVs).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Primary {
    pub hit: bool,
    pub albedo: Vec3,
    pub normal: Vec3,
    pub depth: f32,
    pub uv: glam::Vec2,
    /// Woven debug values at the first scattering vertex (zero elsewhere).
    pub woven: WovenDebug,
    /// 1 when the camera ray crossed a woven yarn gap before its first scattering vertex.
    pub gap: f32,
}

/// The woven material's debug views at the first scattering vertex.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WovenDebug {
    pub yarn_normal: Vec3,
    pub family: f32,
    pub yarn_id: f32,
    pub s: f32,
    pub tau: f32,
    pub uv_offset: glam::Vec2,
}

/// Ray counters of one thread / tile.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Counters {
    pub rays: u64,
    pub shadow_rays: u64,
}

const NO_SLOT: u32 = u32::MAX;

/// Offset a point off the surface along the geometric normal, to the side of `dir`.
#[inline]
fn offset(p: Vec3, ng: Vec3, dir: Vec3, eps: f32) -> Vec3 {
    if ng.dot(dir) >= 0.0 {
        p + ng * eps
    } else {
        p - ng * eps
    }
}

/// Transmittance from `p` along `dir` over `dist` (0 when blocked by an opaque surface).
#[inline]
fn transmittance(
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

/// The vertex's reflection shadow factor for the world direction `wi` (model.md §8). On a
/// planar cloth mesh the woven test uses its flat approximation; on a curved one its second
/// lookup is traced: from the yarn point `P_Y` below (or above) the mesh along `±wi` to the
/// fabric mesh itself, then the light-side parallax at that mesh point. `wo_l` is the vertex's
/// `ctx.wo` in the local shading frame (computed once per vertex by the caller); `cache` holds
/// the flat test's light-independent part, built on first use and shared by the light sample
/// and the BSDF-sampled direction of the vertex.
#[inline(always)]
fn shadow_factor(
    scene: &Scene,
    bh: &BsdfAtHit<'_>,
    hit: &SurfaceHit,
    wo_l: Vec3,
    wi: Vec3,
    cache: &mut ShadowCache,
) -> f32 {
    // Only the woven material shadows; keep the common case free of the call.
    if matches!(bh.bsdf, HitBsdf::Woven(_)) {
        woven_shadow_factor(scene, bh, hit, wo_l, wi, cache)
    } else {
        1.0
    }
}

/// Per-vertex cache of the woven flat shadow test's light-independent part
/// ([`woven_core::woven::WovenMaterial::shadow_query`]): `None` until first used.
type ShadowCache = Option<Option<woven_core::weave::shadow::ShadowQuery>>;

/// [`shadow_factor`] of a woven vertex.
#[inline(never)]
fn woven_shadow_factor(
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
    let geometry = m.geometry();
    // Shadowing off, or the light behind the cloth: lit, no trace.
    if !m.shadowing() || wi_l.dot(p.ng) * wo_l.dot(p.ng) <= 0.0 {
        return 1.0;
    }
    let h = y.hit();
    let p_y = ctx.position + bh.frame.to_world(geometry.shadow_origin(p, wo_l, h));
    // P_Y lies below the mesh for a positive depth (then the light ray crosses it going
    // towards the light) and above it for a negative one (then the mesh lies behind P_Y).
    let dir = if h.depth >= 0.0 { wi } else { -wi };
    let reach = 4.0 * (h.depth.abs() + h.radius + h.radius_other) / wi_l.z.abs().max(0.05);
    match scene.intersect(p_y, dir, 0.0, reach, u32::MAX) {
        Some(h2) if h2.ctx.instance == ctx.instance => {
            let c2 = &h2.ctx;
            let f2 = &c2.frame;
            let p2 = MeshPoint {
                uv: c2.uv,
                dpdu: f2.to_local(c2.dpdu),
                dpdv: f2.to_local(c2.dpdv),
                ng: f2.to_local(c2.geometric_normal),
            };
            if geometry.visible_from(&p2, f2.to_local(wi), h) {
                1.0
            } else {
                0.0
            }
        }
        // The fabric mesh is not where the yarn geometry says (a fold, an edge): flat test.
        _ => flat(),
    }
}

/// Radiance along the camera ray `(o, d)`; also fills the primary-hit record.
///
/// Inlined into the render loop: as a call per sample, its entry re-loaded and spilled the
/// scene's loop-invariant fields every time (about 100 instructions per sample on the
/// diffuse Mitsuba quad, 6 % of the sample's cost).
#[inline(always)]
pub(crate) fn li(
    scene: &Scene,
    mut o: Vec3,
    mut d: Vec3,
    sampler: &mut Sampler,
    opts: &PathOptions,
    counters: &mut Counters,
    primary: &mut Primary,
) -> Vec3 {
    let eps = scene.eps();
    let n_lights = scene.lights.len();
    let sel_pdf = if n_lights > 0 {
        1.0 / n_lights as f32
    } else {
        0.0
    };
    let mut l = Vec3::ZERO;
    let mut beta = Vec3::ONE;
    let mut bounces = 0u32;
    let mut nulls = 0u32;
    let mut skip = NO_SLOT;
    let mut prev_pdf = 0.0f32;
    let mut prev_delta = true;
    // BSDF-only: every emitter hit gets full weight.
    let full_weight = opts.bsdf_only;
    let mut prev_p = o;
    let mut travelled = 0.0f32;
    loop {
        counters.rays += 1;
        let Some(hit) = scene.intersect(o, d, 0.0, f32::INFINITY, skip) else {
            // Escaped: environment and cone-shaped distant lights.
            if let Some(ei) = scene.env_light
                && let SceneLight::Environment(env) = &scene.lights[ei as usize]
            {
                let le = env.radiance(d);
                let w = if prev_delta || full_weight {
                    1.0
                } else {
                    power_heuristic(prev_pdf, sel_pdf * env.pdf(d))
                };
                l += beta * le * w;
            }
            for &ci in &scene.distant_cones {
                if let SceneLight::Directional {
                    to_light,
                    radiance,
                    cos_max,
                    ..
                } = &scene.lights[ci as usize]
                    && d.dot(*to_light) >= *cos_max
                {
                    let pdf = woven_core::sampling::uniform_cone_pdf(*cos_max);
                    let w = if prev_delta || full_weight {
                        1.0
                    } else {
                        power_heuristic(prev_pdf, sel_pdf * pdf)
                    };
                    l += beta * *radiance * w;
                }
            }
            break;
        };
        let ctx = &hit.ctx;
        travelled += ctx.t;
        let material = &scene.materials[hit.material as usize];

        let le = material.emitted(ctx);
        if le.max_element() > 0.0 {
            let w = if prev_delta || full_weight {
                1.0
            } else {
                let inst = &scene.instances[ctx.instance as usize];
                match inst.light.map(|li| &scene.lights[li as usize]) {
                    Some(SceneLight::Area(a)) => {
                        let d2 = (ctx.position - prev_p).length_squared();
                        let cos_l = ctx.geometric_normal.dot(d).abs();
                        let pdf_l = if cos_l > 0.0 {
                            sel_pdf * d2 / (cos_l * a.area)
                        } else {
                            0.0
                        };
                        power_heuristic(prev_pdf, pdf_l)
                    }
                    _ => 1.0,
                }
            };
            l += beta * le * w;
        }

        // Matched by reference: the event is large (a woven yarn point), and moving the BSDF
        // out of it costs a copy per vertex.
        let event = material.at_hit(ctx);
        match &event {
            SurfaceEvent::Absorb => {
                if !primary.hit && bounces == 0 {
                    *primary = Primary {
                        hit: true,
                        albedo: Vec3::ZERO,
                        normal: ctx.geometric_normal * ctx.geometric_normal.dot(ctx.wo).signum(),
                        depth: travelled,
                        uv: ctx.uv,
                        ..*primary
                    };
                }
                break;
            }
            SurfaceEvent::Null => {
                if bounces == 0 && !primary.hit && matches!(material, Material::Woven(_)) {
                    primary.gap = 1.0;
                }
                nulls += 1;
                if nulls > opts.max_null_events {
                    break;
                }
                o = ctx.position;
                skip = hit.slot;
                continue;
            }
            SurfaceEvent::Scatter(bh) => {
                if bounces == 0 && !primary.hit {
                    let (n, woven) = match &bh.bsdf {
                        HitBsdf::Woven(y) => {
                            let h = y.hit();
                            let debug = WovenDebug {
                                yarn_normal: bh.frame.to_world(h.normal),
                                family: match h.family {
                                    woven_core::YarnFamily::Warp => 1.0,
                                    woven_core::YarnFamily::Weft => 2.0,
                                },
                                yarn_id: h.yarn_id as f32,
                                s: h.s,
                                tau: y.attenuation(),
                                uv_offset: y.uv_offset(),
                            };
                            (bh.frame.to_world(y.frame().n), debug)
                        }
                        _ => (bh.frame.n, WovenDebug::default()),
                    };
                    *primary = Primary {
                        hit: true,
                        albedo: bh.bsdf.albedo().unwrap_or(Vec3::ZERO),
                        normal: if n.dot(ctx.wo) < 0.0 { -n } else { n },
                        depth: travelled,
                        uv: ctx.uv,
                        woven,
                        gap: primary.gap,
                    };
                }
                if bounces >= opts.max_depth {
                    break;
                }
                let p = ctx.position;
                let ng = ctx.geometric_normal;
                let wo_l = bh.frame.to_local(ctx.wo);
                let mut shadow_cache: ShadowCache = None;

                // Next-event estimation.
                if n_lights > 0 && !bh.bsdf.is_delta() && !opts.bsdf_only {
                    let k = ((sampler.next_1d() * n_lights as f32) as usize).min(n_lights - 1);
                    let u = sampler.next_2d();
                    if let Some(ls) = scene.lights[k].sample(p, u) {
                        let wi_l = bh.frame.to_local(ls.wi);
                        // A woven yarn point and a rough conductor give eval and pdf in one call (MIS needs
                        // both).
                        let (f, pdf_b) = match &bh.bsdf {
                            HitBsdf::Woven(y) if !ls.delta => {
                                let (f, pdf) = y.eval_pdf(wo_l, wi_l);
                                (f, Some(pdf))
                            }
                            HitBsdf::Conductor(c) if !ls.delta => {
                                let (f, pdf) = c.eval_pdf(wo_l, wi_l);
                                (f, Some(pdf))
                            }
                            _ => (bh.bsdf.eval(wo_l, wi_l), None),
                        };
                        // The woven shadow test only where the light sample can contribute.
                        let f = if f.max_element() > 0.0 && ls.pdf > 0.0 {
                            f * shadow_factor(scene, bh, &hit, wo_l, ls.wi, &mut shadow_cache)
                        } else {
                            f
                        };
                        if f.max_element() > 0.0 && ls.pdf > 0.0 {
                            let origin = offset(p, ng, ls.wi, eps);
                            let tr = transmittance(
                                scene, origin, ls.wi, ls.dist, hit.slot, opts, counters,
                            );
                            if tr.max_element() > 0.0 {
                                let pl = ls.pdf * sel_pdf;
                                let w = if ls.delta {
                                    1.0
                                } else {
                                    let pdf_b = pdf_b.unwrap_or_else(|| bh.bsdf.pdf(wo_l, wi_l));
                                    power_heuristic(pl, pdf_b)
                                };
                                l += beta * f * ls.li * tr * (w / pl);
                            }
                        }
                    }
                } else {
                    // Keep the random stream aligned between delta and non-delta vertices.
                    sampler.next_1d();
                    sampler.next_2d();
                }

                // BSDF sampling.
                let uc = sampler.next_1d();
                let u = sampler.next_2d();
                let Some(bs) = bh.bsdf.sample(wo_l, uc, u) else {
                    break;
                };
                let wi = bh.frame.to_world(bs.wi).normalize();
                if bounces == 0 && bh.bsdf.albedo().is_none() {
                    primary.albedo = bs.weight;
                }
                beta *= bs.weight * shadow_factor(scene, bh, &hit, wo_l, wi, &mut shadow_cache);
                if !(beta.max_element() > 0.0) {
                    break;
                }
                prev_pdf = bs.pdf;
                prev_delta = bs.delta;
                prev_p = p;
                bounces += 1;
                o = offset(p, ng, wi, eps);
                d = wi;
                skip = hit.slot;

                // Russian roulette.
                if bounces >= opts.rr_depth {
                    let q = beta.max_element().min(0.95);
                    let ur = sampler.next_1d();
                    if ur >= q {
                        break;
                    }
                    beta /= q;
                }
            }
        }
    }
    l
}
