//! Unidirectional path tracing with next-event estimation and multiple importance sampling
//! (power heuristic), Russian roulette, null events (capped) and shadow rays that pass null
//! surfaces.

use glam::{Vec2, Vec3, Vec3A};
use woven_core::Bsdf;
use woven_core::sampling::power_heuristic;

use crate::bsdf::HitBsdf;
use crate::bsdf::{ConductorBsdf, DielectricBsdf, ThinDielectricBsdf};
use crate::light::SceneLight;
use crate::material::{BsdfAtHit, Material, diffuse_albedo, mesh_point};
use crate::sampler::Sampler;
use crate::scene::Scene;
use crate::scene::SurfaceHit;
use woven_core::Lambert;
use woven_core::MeshPoint;
use woven_core::Resolved;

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
type ShadowCache = Option<Option<woven_core::ShadowQuery>>;

/// The vertex's reflection shadow factor for the world direction `wi` (model.md §8). On a
/// planar cloth mesh the woven test uses its flat approximation; on a curved one its second
/// lookup is traced: from the yarn point `P_Y` below (or above) the mesh along `±wi` to the
/// fabric mesh itself, then the light-side parallax at that mesh point. `wo_l` is the vertex's
/// `ctx.wo` in the local shading frame (computed once per vertex by the caller); `cache` holds
/// the flat test's light-independent part, built on first use and shared by the light sample
/// and the BSDF-sampled direction of the vertex.
/// Called only at woven vertices ([`VertexBsdf::WOVEN`]).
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
    // Shadowing off, or the light behind the cloth: lit, no trace.
    let Some(ray) = m.shadow_ray(y, p, wo_l, wi_l) else {
        return 1.0;
    };
    let p_y = ctx.position + bh.frame.to_world(ray.offset);
    let dir = if ray.towards_light { wi } else { -wi };
    match scene.intersect(p_y, dir, 0.0, ray.reach, u32::MAX) {
        Some(h2) if h2.ctx.instance == ctx.instance => {
            let c2 = &h2.ctx;
            let f2 = &c2.frame;
            let p2 = MeshPoint {
                uv: c2.uv,
                dpdu: f2.to_local(c2.dpdu),
                dpdv: f2.to_local(c2.dpdv),
                ng: f2.to_local(c2.geometric_normal),
            };
            m.shadow_from(y, &p2, f2.to_local(wi))
        }
        // The fabric mesh is not where the yarn geometry says (a fold, an edge): flat test.
        _ => flat(),
    }
}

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

/// Next-event estimation's light sample at `p`: a light chosen uniformly (its number skipped
/// when there is one light), then its sample (two numbers, skipped by lights that read none).
/// Draws three numbers from `sampler` in every case; `None` where the light gives no sample.
#[inline(always)]
pub(crate) fn sample_light(
    scene: &Scene,
    sampler: &mut Sampler,
    p: Vec3,
) -> Option<crate::light::LightSample> {
    let n_lights = scene.lights.len();
    // One light: the choice is 0 whatever the number (it is below 1); skip it.
    let k = if n_lights == 1 {
        sampler.skip::<1>();
        0
    } else {
        ((sampler.next_1d() * n_lights as f32) as usize).min(n_lights - 1)
    };
    let light = &scene.lights[k];
    // Point, spot and parallel lights ignore the sample: skip its two numbers.
    let u = if light.uses_sample() {
        sampler.next_2d()
    } else {
        sampler.skip::<2>();
        Vec2::ZERO
    };
    light.sample(p, u)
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
/// when the path ends. The scalar path ([`li`]) and the wide path's lanes at surfaces it does not
/// shade in SIMD (`crate::wide::path`) both run this, so they compute the same bits.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn step<const AOV: bool>(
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

/// The path state carried from vertex to vertex.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PathState {
    /// Radiance gathered so far (`Vec3A`: one SIMD operation per product, the same
    /// per-channel arithmetic as `Vec3`).
    pub(crate) l: Vec3A,
    /// Path throughput.
    pub(crate) beta: Vec3A,
    /// Next ray origin and direction.
    pub(crate) o: Vec3,
    pub(crate) d: Vec3,
    /// Slot the next ray skips (the surface it leaves).
    pub(crate) skip: u32,
    /// Solid-angle pdf and delta flag of the last BSDF sample (MIS of emitters it hits).
    pub(crate) prev_pdf: f32,
    pub(crate) prev_delta: bool,
    /// Position of the last scattering vertex.
    pub(crate) prev_p: Vec3,
    /// Scattering vertices so far.
    pub(crate) bounces: u32,
    /// Null events so far.
    pub(crate) nulls: u32,
    /// Distance along the path from the camera (the depth AOV).
    pub(crate) travelled: f32,
}

impl PathState {
    /// The state of a path starting with the camera ray `(o, d)`.
    #[inline(always)]
    pub(crate) fn new(o: Vec3, d: Vec3) -> PathState {
        PathState {
            l: Vec3A::ZERO,
            beta: Vec3A::ONE,
            o,
            d,
            skip: NO_SLOT,
            prev_pdf: 0.0,
            prev_delta: true,
            prev_p: o,
            bounces: 0,
            nulls: 0,
            travelled: 0.0,
        }
    }
}

/// The BSDF-specific part of a scattering vertex: [`Vertex::scatter`] is compiled once per
/// BSDF type, so the per-call `match` of [`HitBsdf`] (delta test, eval, pdf, sample, the woven
/// shadow test) happens once per vertex instead of once per call.
trait VertexBsdf: Bsdf {
    /// A woven yarn point: the inter-yarn shadow factor applies (model.md §8).
    const WOVEN: bool = false;
    /// [`Bsdf::sample`] reads its `uc` (lobe choice); when false the vertex skips that number
    /// of the stream instead of converting it (`tests::uc_free_bsdfs_ignore_uc`).
    const USES_UC: bool = true;
    /// Only delta lobes (no next-event estimation).
    fn delta_only(&self) -> bool;
    /// `(f · |cos θi|, pdf)` for a light sample; the pdf only where it comes with the value
    /// (otherwise [`Bsdf::pdf`] is called when MIS needs it).
    #[inline(always)]
    fn eval_for_light(&self, wo: Vec3, wi: Vec3, _delta_light: bool) -> (Vec3, Option<f32>) {
        (self.eval(wo, wi), None)
    }
}

impl VertexBsdf for Lambert {
    const USES_UC: bool = false;
    #[inline(always)]
    fn delta_only(&self) -> bool {
        false
    }
}

impl VertexBsdf for ConductorBsdf {
    const USES_UC: bool = false;
    #[inline(always)]
    fn delta_only(&self) -> bool {
        self.alpha < crate::bsdf::microfacet::SMOOTH_ALPHA
    }
    /// Eval and pdf share the half vector, `D` and `Λ(wo)`.
    #[inline(always)]
    fn eval_for_light(&self, wo: Vec3, wi: Vec3, delta_light: bool) -> (Vec3, Option<f32>) {
        if delta_light {
            (self.eval(wo, wi), None)
        } else {
            let (f, pdf) = self.eval_pdf(wo, wi);
            (f, Some(pdf))
        }
    }
}

impl VertexBsdf for DielectricBsdf {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        self.alpha < crate::bsdf::microfacet::SMOOTH_ALPHA || self.eta == 1.0
    }
}

impl VertexBsdf for ThinDielectricBsdf {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        true
    }
}

impl VertexBsdf for woven_core::YarnPoint<'_> {
    const WOVEN: bool = true;
    #[inline(always)]
    fn delta_only(&self) -> bool {
        false
    }
    /// The BYSDF gives eval and pdf in one call.
    #[inline(always)]
    fn eval_for_light(&self, wo: Vec3, wi: Vec3, delta_light: bool) -> (Vec3, Option<f32>) {
        if delta_light {
            (self.eval(wo, wi), None)
        } else {
            let (f, pdf) = self.eval_pdf(wo, wi);
            (f, Some(pdf))
        }
    }
}

impl VertexBsdf for crate::explicit_yarn::ExplicitYarnHit<'_> {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        false
    }
}

/// A surface hit of the path: what [`Vertex::vertex`] reads besides the path state.
struct Vertex<'s, 'h> {
    scene: &'s Scene,
    hit: &'h SurfaceHit,
    eps: f32,
    sel_pdf: f32,
    /// Distance along the path from the camera to the hit (the depth AOV).
    travelled: f32,
}

impl<'s> Vertex<'s, '_> {
    /// A scattering vertex with BSDF `b` (the variant inside `bh.bsdf`): the primary-hit
    /// record, the depth cap, then [`Vertex::scatter`]. False when the path ends here.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn vertex<B: VertexBsdf, const AOV: bool>(
        &self,
        b: &B,
        bh: &BsdfAtHit<'s>,
        st: &mut PathState,
        sampler: &mut Sampler,
        opts: &PathOptions,
        counters: &mut Counters,
        primary: &mut Primary,
    ) -> bool {
        let ctx = &self.hit.ctx;
        if !AOV {
            primary.hit |= st.bounces == 0;
        } else if st.bounces == 0 && !primary.hit {
            let (n, woven) = match &bh.bsdf {
                HitBsdf::Woven(y) => {
                    let debug = WovenDebug {
                        yarn_normal: bh.frame.to_world(y.normal()),
                        family: match y.family() {
                            woven_core::YarnFamily::Warp => 1.0,
                            woven_core::YarnFamily::Weft => 2.0,
                        },
                        yarn_id: y.yarn_id() as f32,
                        s: y.s(),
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
                depth: self.travelled,
                uv: ctx.uv,
                woven,
                gap: primary.gap,
            };
        }
        if st.bounces >= opts.max_depth {
            return false;
        }
        self.scatter::<B, AOV>(b, bh, st, sampler, opts, counters, primary)
    }

    /// Next-event estimation and BSDF sampling at the vertex with BSDF `b` (the vertex's
    /// `bh.bsdf`, unwrapped); updates `st` for the next ray. False when the path ends here.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn scatter<B: VertexBsdf, const AOV: bool>(
        &self,
        b: &B,
        bh: &BsdfAtHit<'s>,
        st: &mut PathState,
        sampler: &mut Sampler,
        opts: &PathOptions,
        counters: &mut Counters,
        primary: &mut Primary,
    ) -> bool {
        let (scene, hit) = (self.scene, self.hit);
        let frame = &bh.frame;
        let ctx = &hit.ctx;
        let n_lights = scene.lights.len();
        let p = ctx.position;
        let ng = ctx.geometric_normal;
        let wo_l = frame.to_local(ctx.wo);
        let mut shadow_cache: ShadowCache = None;
        let shadow = |wi: Vec3, cache: &mut ShadowCache| {
            if B::WOVEN {
                woven_shadow_factor(scene, bh, hit, wo_l, wi, cache)
            } else {
                1.0
            }
        };

        // Next-event estimation.
        if n_lights > 0 && !b.delta_only() && !opts.bsdf_only {
            if let Some(ls) = sample_light(scene, sampler, p) {
                let wi_l = frame.to_local(ls.wi);
                let (f, pdf_b) = b.eval_for_light(wo_l, wi_l, ls.delta);
                // The woven shadow test only where the light sample can contribute.
                let f = if f.max_element() > 0.0 && ls.pdf > 0.0 {
                    f * shadow(ls.wi, &mut shadow_cache)
                } else {
                    f
                };
                if f.max_element() > 0.0 && ls.pdf > 0.0 {
                    let origin = offset(p, ng, ls.wi, self.eps);
                    let tr = transmittance(scene, origin, ls.wi, ls.dist, hit.slot, opts, counters);
                    if tr.max_element() > 0.0 {
                        let pl = ls.pdf * self.sel_pdf;
                        let w = if ls.delta {
                            1.0
                        } else {
                            let pdf_b = pdf_b.unwrap_or_else(|| b.pdf(wo_l, wi_l));
                            power_heuristic(pl, pdf_b)
                        };
                        st.l += st.beta
                            * Vec3A::from(f)
                            * Vec3A::from(ls.li)
                            * Vec3A::from(tr)
                            * (w / pl);
                    }
                }
            }
        } else {
            // Keep the random stream aligned between delta and non-delta vertices.
            sampler.skip::<3>();
        }

        // BSDF sampling.
        let uc = if B::USES_UC {
            sampler.next_1d()
        } else {
            sampler.skip::<1>();
            0.0
        };
        let u = sampler.next_2d();
        let Some(bs) = b.sample(wo_l, uc, u) else {
            return false;
        };
        let wi = frame.to_world(bs.wi).normalize();
        if AOV && st.bounces == 0 && bh.bsdf.albedo().is_none() {
            primary.albedo = bs.weight;
        }
        st.beta *= Vec3A::from(bs.weight) * shadow(wi, &mut shadow_cache);
        if !(st.beta.max_element() > 0.0) {
            return false;
        }
        st.prev_pdf = bs.pdf;
        st.prev_delta = bs.delta;
        st.prev_p = p;
        st.bounces += 1;
        st.o = offset(p, ng, wi, self.eps);
        st.d = wi;
        st.skip = hit.slot;

        // Russian roulette.
        if st.bounces >= opts.rr_depth {
            let q = st.beta.max_element().min(0.95);
            let ur = sampler.next_1d();
            if ur >= q {
                return false;
            }
            st.beta /= q;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The BSDFs marked `USES_UC = false` give the same sample for any `uc` (so skipping the
    /// number does not change an image), over directions on both sides and many `u`.
    #[test]
    fn uc_free_bsdfs_ignore_uc() {
        fn check<B: VertexBsdf>(b: &B) {
            assert!(!B::USES_UC);
            let mut n = 0;
            for i in 0..16 {
                let t = 0.05 + 0.1 * i as f32;
                for side in [1.0f32, -1.0] {
                    let wo = Vec3::new(t.cos() * 0.6, t.sin() * 0.6, side * 0.8).normalize();
                    for j in 0..16 {
                        let u =
                            Vec2::new((j as f32 + 0.5) / 16.0, ((j * 7 % 16) as f32 + 0.5) / 16.0);
                        let a = b.sample(wo, 0.01, u);
                        let c = b.sample(wo, 0.99, u);
                        match (a, c) {
                            (None, None) => {}
                            (Some(a), Some(c)) => {
                                assert_eq!(
                                    (a.wi, a.weight, a.pdf, a.delta),
                                    (c.wi, c.weight, c.pdf, c.delta)
                                );
                                n += 1;
                            }
                            _ => panic!("uc changed whether a sample exists"),
                        }
                    }
                }
            }
            assert!(n > 100, "only {n} samples compared");
        }
        check(&Lambert {
            albedo: Vec3::new(0.8, 0.5, 0.2),
        });
        for alpha in [0.0, 0.3] {
            check(&ConductorBsdf {
                eta: Vec3::new(0.143, 0.374, 1.442),
                k: Vec3::new(3.983, 2.385, 1.603),
                alpha,
            });
        }
    }
}
