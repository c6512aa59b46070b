//! The path loop: from the camera ray to the end of the path, one surface at a time.

use glam::{Vec3, Vec3A};
use woven_core::sampling::{power_heuristic, uniform_cone_pdf};

use super::primary::Primary;
use super::state::{Counters, PathContext, PathOptions, PathState};
use super::vertex::Vertex;
use crate::bsdf::HitBsdf;
use crate::hit::SurfaceHit;
use crate::light::SceneLight;
use crate::material::{BsdfAtHit, Material, surface_event};
use crate::sampler::Sampler;
use crate::scene::Scene;

/// Radiance along the camera ray `(o, d)`; also fills the primary-hit record: with `AOV`
/// false only [`Primary::hit`] (the alpha channel), everything else stays untouched, so a
/// render without AOVs carries none of the record's state through the path loop.
///
/// Inlined into the render loop, so that the scene's loop-invariant fields stay in registers
/// across the samples of a pixel.
#[inline(always)]
pub(crate) fn li<const AOV: bool>(
    scene: &Scene,
    o: Vec3,
    d: Vec3,
    sampler: &mut Sampler,
    opts: &PathOptions,
    counters: &mut Counters,
    primary: &mut Primary,
) -> Vec3 {
    let cx = PathContext::new(scene, opts);
    let mut st = PathState::new(o, d);
    loop {
        counters.rays += 1;
        // Borrowed where `intersect` wrote it (moving the hit out of the `Option` copies it).
        let found = scene.intersect(st.o, st.d, 0.0, f32::INFINITY, st.skip);
        let Some(hit) = &found else {
            add_escaped(&cx, &mut st);
            break;
        };
        if !surface::<AOV>(&cx, hit, &mut st, sampler, counters, primary) {
            break;
        }
    }
    Vec3::from(st.l)
}

/// Adds to `st.l` what the ray escaping the scene along `st.d` brings back: the environment's
/// radiance and the cone-shaped distant lights it points into, each MIS-weighted against the
/// BSDF sample that chose `st.d`.
#[inline(always)]
fn add_escaped(cx: &PathContext<'_>, st: &mut PathState) {
    let (scene, d) = (cx.scene, st.d);
    // A delta sample cannot be chosen by light sampling (and BSDF-only rendering has none).
    let unweighted = st.prev_delta || cx.opts.bsdf_only;
    let mis = |pdf_light: f32| power_heuristic(st.prev_pdf, cx.light_pdf * pdf_light);
    if let Some(ei) = scene.env_light
        && let SceneLight::Environment(env) = &scene.lights[ei as usize]
    {
        let le = env.radiance(d);
        let w = if unweighted { 1.0 } else { mis(env.pdf(d)) };
        st.l += st.beta * Vec3A::from(le) * w;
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
            let w = if unweighted {
                1.0
            } else {
                mis(uniform_cone_pdf(*cos_max))
            };
            st.l += st.beta * Vec3A::from(*radiance) * w;
        }
    }
}

/// The path meets the surface of `hit`: its material's [`crate::material::SurfaceEvent`], then a scattering
/// vertex, a null event (the ray continues unchanged) or the end of the path at an emitter.
/// Updates `st` for the next ray; false when the path ends.
#[inline(always)]
fn surface<const AOV: bool>(
    cx: &PathContext<'_>,
    hit: &SurfaceHit,
    st: &mut PathState,
    sampler: &mut Sampler,
    counters: &mut Counters,
    primary: &mut Primary,
) -> bool {
    let ctx = &hit.ctx;
    st.travelled += ctx.t;
    let material = &cx.scene.materials[hit.material as usize];
    let v = Vertex { cx, hit };
    macro_rules! null_event {
        ($gap:expr) => {{
            if AOV && $gap && st.bounces == 0 && !primary.hit {
                primary.gap = 1.0;
            }
            st.nulls += 1;
            if st.nulls > cx.opts.max_null_events {
                return false;
            }
            st.o = ctx.position;
            st.skip = hit.slot;
            return true;
        }};
    }
    macro_rules! scatter {
        ($variant:ident, $bsdf:expr, $frame:expr, $woven:expr) => {{
            let bh = BsdfAtHit {
                frame: $frame,
                bsdf: HitBsdf::$variant($bsdf),
                woven: $woven,
            };
            let HitBsdf::$variant(b) = &bh.bsdf else {
                unreachable!()
            };
            v.scatter::<_, AOV>(b, &bh, st, sampler, counters, primary)
        }};
    }
    macro_rules! absorb {
        () => {{
            add_emitted(cx, hit, material, st);
            if !AOV {
                primary.hit |= st.bounces == 0;
            } else if !primary.hit && st.bounces == 0 {
                primary.record_emitter(ctx, st.travelled);
            }
            false
        }};
    }
    surface_event!(material, ctx, scatter, null_event, absorb)
}

/// Adds to `st.l` the radiance `material` emits at `hit` towards the path, MIS-weighted against
/// the BSDF sample that found it (area lights; 0 for every material but an emitter).
#[inline(always)]
fn add_emitted(cx: &PathContext<'_>, hit: &SurfaceHit, material: &Material, st: &mut PathState) {
    let ctx = &hit.ctx;
    let le = material.emitted(ctx);
    if !(le.max_element() > 0.0) {
        return;
    }
    let w = if st.prev_delta || cx.opts.bsdf_only {
        1.0
    } else {
        let scene = cx.scene;
        let inst = &scene.instances[ctx.instance as usize];
        match inst.light.map(|li| &scene.lights[li as usize]) {
            Some(SceneLight::Area(a)) => {
                let d2 = (ctx.position - st.prev_p).length_squared();
                let cos_l = ctx.geometric_normal.dot(st.d).abs();
                let pdf_l = if cos_l > 0.0 {
                    cx.light_pdf * d2 / (cos_l * a.area)
                } else {
                    0.0
                };
                power_heuristic(st.prev_pdf, pdf_l)
            }
            _ => 1.0,
        }
    };
    st.l += st.beta * Vec3A::from(le) * w;
}
