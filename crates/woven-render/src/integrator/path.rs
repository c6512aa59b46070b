//! The path loop: camera ray to the end of the path, one segment at a time.

use glam::{Vec3, Vec3A};
use woven_core::lambert::Lambert;
use woven_core::sampling::power_heuristic;
use woven_core::woven::Resolved;

use super::primary::Primary;
use super::state::{Counters, PathOptions, PathState};
use super::vertex::Vertex;
use crate::bsdf::{ConductorBsdf, DielectricBsdf, HitBsdf, ThinDielectricBsdf};
use crate::hit::SurfaceHit;
use crate::light::SceneLight;
use crate::material::{BsdfAtHit, Material, diffuse_albedo, mesh_point};
use crate::sampler::Sampler;
use crate::scene::Scene;

/// Radiance along the camera ray `(o, d)`; also fills the primary-hit record: with `AOV`
/// false only [`Primary::hit`] (the alpha channel), everything else stays untouched, so a
/// render without AOVs carries none of the record's state through the path loop.
///
/// Inlined into the render loop: as a call per sample, its entry re-loaded and spilled the
/// scene's loop-invariant fields every time (about 100 instructions per sample on the
/// diffuse Mitsuba quad, 6 % of the sample's cost).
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
    let (eps, sel_pdf) = path_constants(scene);
    let mut st = PathState::new(o, d);
    loop {
        counters.rays += 1;
        // Borrowed where `intersect` wrote it: moving the hit out of the `Option` copied it
        // once per ray.
        let found = scene.intersect(st.o, st.d, 0.0, f32::INFINITY, st.skip);
        if !step::<AOV>(
            scene, &found, eps, sel_pdf, &mut st, sampler, opts, counters, primary,
        ) {
            break;
        }
    }
    Vec3::from(st.l)
}

/// `l` plus what a ray escaping the scene along `d` brings back with throughput `beta`: the
/// environment's radiance and the cone-shaped distant lights it points into, each
/// MIS-weighted against the BSDF sample (`prev_pdf`, `prev_delta`) that chose `d`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn add_escaped(
    scene: &Scene,
    mut l: Vec3A,
    d: Vec3,
    beta: Vec3A,
    prev_pdf: f32,
    prev_delta: bool,
    sel_pdf: f32,
    opts: &PathOptions,
) -> Vec3A {
    if let Some(ei) = scene.env_light
        && let SceneLight::Environment(env) = &scene.lights[ei as usize]
    {
        let le = env.radiance(d);
        let w = if prev_delta || opts.bsdf_only {
            1.0
        } else {
            power_heuristic(prev_pdf, sel_pdf * env.pdf(d))
        };
        l += beta * Vec3A::from(le) * w;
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
            let w = if prev_delta || opts.bsdf_only {
                1.0
            } else {
                power_heuristic(prev_pdf, sel_pdf * pdf)
            };
            l += beta * Vec3A::from(*radiance) * w;
        }
    }
    l
}

/// The scene's ray offset and light-selection probability (uniform over its lights).
#[inline(always)]
pub(crate) fn path_constants(scene: &Scene) -> (f32, f32) {
    let n_lights = scene.lights.len();
    let sel_pdf = if n_lights > 0 {
        1.0 / n_lights as f32
    } else {
        0.0
    };
    (scene.eps(), sel_pdf)
}

/// One segment of a path: what the ray `(st.o, st.d)` found (`found`, the closest hit, or
/// `None` when it escaped) is scored and scattered, and `st` is updated for the next ray. False
/// when the path ends.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step<const AOV: bool>(
    scene: &Scene,
    found: &Option<SurfaceHit>,
    eps: f32,
    sel_pdf: f32,
    st: &mut PathState,
    sampler: &mut Sampler,
    opts: &PathOptions,
    counters: &mut Counters,
    primary: &mut Primary,
) -> bool {
    let Some(hit) = &found else {
        // Escaped: environment and cone-shaped distant lights.
        st.l = add_escaped(
            scene,
            st.l,
            st.d,
            st.beta,
            st.prev_pdf,
            st.prev_delta,
            sel_pdf,
            opts,
        );
        return false;
    };
    let ctx = &hit.ctx;
    st.travelled += ctx.t;
    let material = &scene.materials[hit.material as usize];

    // The surface event, as `Material::at_hit` makes it, but dispatched here on the
    // material: each arm builds its BSDF with the variant known, so the vertex code
    // (compiled per BSDF type) gets it without a `SurfaceEvent` built in memory and
    // matched twice.
    let frame = ctx.frame;
    let v = Vertex {
        scene,
        hit,
        eps,
        sel_pdf,
        travelled: st.travelled,
    };
    /// The ray passes the surface unchanged (not a bounce); `$gap`: a woven yarn gap.
    macro_rules! null_event {
        ($gap:expr) => {{
            if AOV && $gap && st.bounces == 0 && !primary.hit {
                primary.gap = 1.0;
            }
            st.nulls += 1;
            if st.nulls > opts.max_null_events {
                return false;
            }
            st.o = ctx.position;
            st.skip = hit.slot;
            return true;
        }};
    }
    /// A scattering vertex with the BSDF variant `$variant` built from `$bsdf`.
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
            v.vertex::<_, AOV>(b, &bh, st, sampler, opts, counters, primary)
        }};
    }
    match material {
        Material::Diffuse {
            reflectance,
            texture,
        } => {
            let albedo = diffuse_albedo(*reflectance, texture, ctx.uv);
            scatter!(Lambert, Lambert { albedo }, frame, None)
        }
        Material::Conductor { eta, k, roughness } => scatter!(
            Conductor,
            ConductorBsdf {
                eta: *eta,
                k: *k,
                alpha: *roughness,
            },
            frame,
            None
        ),
        Material::Dielectric { ior, roughness } => {
            // Dielectrics need the outside on +z: orient the shading frame with the
            // geometric normal (front face = outside).
            let frame = if frame.n.dot(ctx.geometric_normal) < 0.0 {
                frame.flipped()
            } else {
                frame
            };
            scatter!(
                Dielectric,
                DielectricBsdf {
                    eta: *ior,
                    alpha: *roughness,
                },
                frame,
                None
            )
        }
        Material::ThinDielectric { ior } => {
            scatter!(
                ThinDielectric,
                ThinDielectricBsdf { eta: *ior },
                frame,
                None
            )
        }
        Material::Emission { .. } => {
            // Only emitters emit (`Material::emitted` is zero elsewhere): the emitted
            // radiance, MIS-weighted against the BSDF sample that found it.
            let le = material.emitted(ctx);
            if le.max_element() > 0.0 {
                let w = if st.prev_delta || opts.bsdf_only {
                    1.0
                } else {
                    let inst = &scene.instances[ctx.instance as usize];
                    match inst.light.map(|li| &scene.lights[li as usize]) {
                        Some(SceneLight::Area(a)) => {
                            let d2 = (ctx.position - st.prev_p).length_squared();
                            let cos_l = ctx.geometric_normal.dot(st.d).abs();
                            let pdf_l = if cos_l > 0.0 {
                                sel_pdf * d2 / (cos_l * a.area)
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
            if !AOV {
                primary.hit |= st.bounces == 0;
            } else if !primary.hit && st.bounces == 0 {
                *primary = Primary {
                    hit: true,
                    albedo: Vec3::ZERO,
                    normal: ctx.geometric_normal * ctx.geometric_normal.dot(ctx.wo).signum(),
                    depth: st.travelled,
                    uv: ctx.uv,
                    ..*primary
                };
            }
            false
        }
        Material::Null => null_event!(false),
        Material::Woven(m) => {
            let p = mesh_point(ctx);
            match m.resolve(&p, frame.to_local(ctx.wo)) {
                Resolved::Gap => null_event!(true),
                Resolved::Yarn(y) => scatter!(Woven, y, frame, Some((&**m, p))),
            }
        }
        Material::ExplicitYarn(m) => {
            let (frame, bsdf) = m.at_hit(ctx);
            scatter!(ExplicitYarn, bsdf, frame, None)
        }
    }
}
