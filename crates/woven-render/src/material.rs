//! Materials (a closed enum) and the per-hit material evaluation: the hook through which the
//! woven material (model.md §9) plugs into the integrator.
//!
//! Per path vertex a material gives a [`SurfaceEvent`] ([`Material::at_hit`]; the path
//! integrator builds the same events inline, see there):
//! - [`SurfaceEvent::Scatter`]: a BSDF in the local shading frame plus a per-vertex
//!   multiplicative reflection shadow factor ([`BsdfAtHit::shadow_factor`]) applied to both the
//!   light sample and the BSDF-sampled direction (so MIS combines estimators of one integrand;
//!   the woven inter-yarn shadow of model.md §8 plugs in there);
//! - [`SurfaceEvent::Null`]: the ray continues unchanged; not a bounce (woven yarn gaps, delta
//!   transmission, model.md §9 step 2); capped per path by
//!   [`crate::RenderSettings::max_null_events`];
//! - [`SurfaceEvent::Absorb`]: the path ends here (after adding [`Material::emitted`]).
//!
//! Shadow rays call [`Material::shadow_transmission`] at every surface they cross: 0 for opaque
//! surfaces, 1 for null ones. A material that returns `Null` with some probability must return
//! the same probability (or weight) here, so that light reaching a point through it is counted
//! once by next-event estimation and not again by the unchanged continuing ray.

use std::sync::Arc;

use glam::{Vec2, Vec3};
use woven_core::Frame;
use woven_core::Lambert;
use woven_core::MeshPoint;
use woven_core::{Resolved, WovenMaterial};

use crate::bsdf::microfacet::SMOOTH_ALPHA;
use crate::bsdf::{ConductorBsdf, DielectricBsdf, HitBsdf, ThinDielectricBsdf};
use crate::explicit_yarn::ExplicitYarn;
use crate::texture::Texture;

/// Named metals with RGB complex indices of refraction (approximate optical constants of the
/// pure metals sampled near 650, 550 and 450 nm).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metal {
    /// Au.
    Gold,
    /// Ag.
    Silver,
    /// Cu.
    Copper,
    /// Al.
    Aluminium,
}

impl Metal {
    /// `(eta, k)` per RGB channel.
    pub fn eta_k(self) -> (Vec3, Vec3) {
        match self {
            Metal::Gold => (
                Vec3::new(0.143, 0.374, 1.442),
                Vec3::new(3.983, 2.385, 1.603),
            ),
            Metal::Silver => (
                Vec3::new(0.155, 0.117, 0.138),
                Vec3::new(4.828, 3.122, 2.147),
            ),
            Metal::Copper => (
                Vec3::new(0.200, 0.924, 1.102),
                Vec3::new(3.912, 2.452, 2.142),
            ),
            Metal::Aluminium => (
                Vec3::new(1.657, 0.880, 0.521),
                Vec3::new(9.224, 6.270, 4.837),
            ),
        }
    }
}

/// A surface material (closed enum, dispatched by `match`).
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lambertian reflection: `reflectance`, multiplied by the texture at the hit's UV if any.
    Diffuse {
        /// RGB reflectance in `[0, 1]`.
        reflectance: Vec3,
        /// Optional image texture (multiplies `reflectance`).
        texture: Option<Arc<Texture>>,
    },
    /// A rough (GGX) or smooth conductor.
    Conductor {
        /// Real part of the complex IOR (RGB, > 0).
        eta: Vec3,
        /// Extinction coefficient (RGB, ≥ 0).
        k: Vec3,
        /// GGX `α` in `[0, 1]` (0: a perfect mirror).
        roughness: f32,
    },
    /// A rough or smooth dielectric interface (glass, water); the front side (geometric normal
    /// side) is outside.
    Dielectric {
        /// IOR inside / outside (> 0).
        ior: f32,
        /// GGX `α` in `[0, 1]` (0: smooth).
        roughness: f32,
    },
    /// A thin dielectric slab (window glass): mirror reflection and straight transmission.
    ThinDielectric {
        /// IOR of the slab (> 0).
        ior: f32,
    },
    /// An emitter (area light when put on a mesh instance); absorbs all light.
    Emission {
        /// Emitted radiance, RGB (≥ 0).
        radiance: Vec3,
        /// Emit from both faces (otherwise only the front face, the winding normal side).
        two_sided: bool,
    },
    /// Invisible: every hit is a null event; rays and shadow rays pass unchanged.
    Null,
    /// The texture-free woven fabric model (woven-core): parallax and pattern mapping at every
    /// hit; a yarn gap is a null event (delta transmission), a yarn point scatters with the
    /// four-lobe BYSDF and inter-yarn shadowing. Needs a UV layout on the mesh.
    Woven(Arc<WovenMaterial>),
    /// One yarn family of the explicit-yarn reference (tessellated tubes as real geometry,
    /// [`crate::explicit_yarn`]): entry and exit vertices on the tube, the BYSDF lobes at each,
    /// Beer–Lambert attenuation over the segment inside (model.md §5.11). Opaque to shadow
    /// rays. Needs the meshes of [`crate::explicit_yarn::ExplicitYarnCloth`] (their `dP/dU` is
    /// the tube direction).
    ExplicitYarn(Arc<ExplicitYarn>),
}

/// Everything a material may use at a surface hit (world space unless stated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitContext {
    /// Hit position.
    pub position: Vec3,
    /// Unit geometric normal (the triangle winding's front side).
    pub geometric_normal: Vec3,
    /// Shading frame (`n` = interpolated shading normal, `t` along `dP/dU`).
    pub frame: Frame,
    /// Texture coordinates.
    pub uv: Vec2,
    /// `dP/dU` (interpolated per-vertex tangent).
    pub dpdu: Vec3,
    /// `dP/dV` (interpolated per-vertex tangent).
    pub dpdv: Vec3,
    /// Unit direction towards the previous path vertex (camera side).
    pub wo: Vec3,
    /// Ray distance of the hit.
    pub t: f32,
    /// Instance id (index in the order of [`crate::SceneBuilder::add_instance`]).
    pub instance: u32,
    /// Triangle index within the instance's mesh.
    pub primitive: u32,
}

/// The per-hit BSDF, in the local shading frame `frame`, plus the vertex's shadow factor.
#[derive(Clone, Copy, Debug)]
pub struct BsdfAtHit<'a> {
    /// The local shading frame in which `bsdf` works.
    pub frame: Frame,
    /// The BSDF.
    pub bsdf: HitBsdf<'a>,
    /// For a woven yarn point: its material and the mesh point it was resolved at (the
    /// inter-yarn shadow test needs both).
    pub woven: Option<(&'a WovenMaterial, MeshPoint)>,
}

impl BsdfAtHit<'_> {
    /// Multiplicative reflection shadow factor in `[0, 1]` for the world directions `wo`
    /// (towards the camera) and `wi` (towards the light); applied to both the light sample and
    /// the BSDF-sampled direction, so MIS combines estimators of one integrand. 1 for every
    /// material but the woven one, whose inter-yarn shadow test (model.md §8, paper §6.3) runs
    /// here (itself 1 for light behind the cloth and with shadowing off).
    #[inline]
    pub fn shadow_factor(&self, wo: Vec3, wi: Vec3) -> f32 {
        match (&self.bsdf, &self.woven) {
            (HitBsdf::Woven(y), Some((m, p))) => {
                m.shadow(y, p, self.frame.to_local(wo), self.frame.to_local(wi))
            }
            _ => 1.0,
        }
    }
}

/// The woven material's view of a mesh hit: UV, `dP/dU`, `dP/dV` and the geometric normal in
/// the local shading frame.
#[inline]
pub(crate) fn mesh_point(ctx: &HitContext) -> MeshPoint {
    let f = &ctx.frame;
    MeshPoint {
        uv: ctx.uv,
        dpdu: f.to_local(ctx.dpdu),
        dpdv: f.to_local(ctx.dpdv),
        ng: f.to_local(ctx.geometric_normal),
    }
}

/// What happens to a path at a surface.
// Returned by value once per hit; boxing the scatter variant would allocate per sample.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub enum SurfaceEvent<'a> {
    /// A scattering vertex.
    Scatter(BsdfAtHit<'a>),
    /// The ray continues unchanged (not a bounce).
    Null,
    /// The path ends (emitters are black).
    Absorb,
}

const _: () = assert!(std::mem::size_of::<SurfaceEvent>() <= 400);

impl Material {
    /// A rough conductor made of a named metal.
    pub fn metal(metal: Metal, roughness: f32) -> Material {
        let (eta, k) = metal.eta_k();
        Material::Conductor { eta, k, roughness }
    }

    /// Checks the parameters; the error text names the offending one.
    pub(crate) fn validate(&self) -> Result<(), &'static str> {
        let unit = |r: f32| r.is_finite() && (0.0..=1.0).contains(&r);
        let nonneg = |v: Vec3| v.is_finite() && v.min_element() >= 0.0;
        match self {
            Material::Diffuse {
                reflectance,
                texture,
            } => {
                if !nonneg(*reflectance) || reflectance.max_element() > 1.0 {
                    return Err("reflectance must be in [0, 1]");
                }
                if let Some(t) = texture
                    && !t.is_valid()
                {
                    return Err("texture: texel count does not match width × height");
                }
            }
            Material::Conductor { eta, k, roughness } => {
                if !nonneg(*eta) || eta.min_element() <= 0.0 {
                    return Err("eta must be finite and > 0");
                }
                if !nonneg(*k) {
                    return Err("k must be finite and >= 0");
                }
                if !unit(*roughness) {
                    return Err("roughness must be in [0, 1]");
                }
            }
            Material::Dielectric { ior, roughness } => {
                if !(ior.is_finite() && *ior > 0.0) {
                    return Err("ior must be finite and > 0");
                }
                if !unit(*roughness) {
                    return Err("roughness must be in [0, 1]");
                }
            }
            Material::ThinDielectric { ior } => {
                if !(ior.is_finite() && *ior > 0.0) {
                    return Err("ior must be finite and > 0");
                }
            }
            Material::Emission { radiance, .. } => {
                if !nonneg(*radiance) {
                    return Err("radiance must be finite and >= 0");
                }
            }
            Material::Null | Material::Woven(_) | Material::ExplicitYarn(_) => {}
        }
        Ok(())
    }

    /// The surface event at a hit.
    ///
    /// The path integrator (`integrator::li`) builds the same events itself, one `match` arm
    /// per material, so that each BSDF reaches the vertex code with its variant known: a
    /// change here must be made there too.
    #[inline(always)]
    pub fn at_hit(&self, ctx: &HitContext) -> SurfaceEvent<'_> {
        let frame = ctx.frame;
        let bsdf = match self {
            Material::Diffuse {
                reflectance,
                texture,
            } => HitBsdf::Lambert(Lambert {
                albedo: diffuse_albedo(*reflectance, texture, ctx.uv),
            }),
            Material::Conductor { eta, k, roughness } => HitBsdf::Conductor(ConductorBsdf {
                eta: *eta,
                k: *k,
                alpha: *roughness,
            }),
            Material::Dielectric { ior, roughness } => HitBsdf::Dielectric(DielectricBsdf {
                eta: *ior,
                alpha: *roughness,
            }),
            Material::ThinDielectric { ior } => {
                HitBsdf::ThinDielectric(ThinDielectricBsdf { eta: *ior })
            }
            Material::Emission { .. } => return SurfaceEvent::Absorb,
            Material::Null => return SurfaceEvent::Null,
            Material::Woven(m) => {
                let p = mesh_point(ctx);
                return match m.resolve(&p, frame.to_local(ctx.wo)) {
                    Resolved::Gap => SurfaceEvent::Null,
                    Resolved::Yarn(y) => SurfaceEvent::Scatter(BsdfAtHit {
                        frame,
                        bsdf: HitBsdf::Woven(y),
                        woven: Some((m, p)),
                    }),
                };
            }
            Material::ExplicitYarn(m) => {
                let (frame, bsdf) = m.at_hit(ctx);
                return SurfaceEvent::Scatter(BsdfAtHit {
                    frame,
                    bsdf: HitBsdf::ExplicitYarn(bsdf),
                    woven: None,
                });
            }
        };
        // Dielectrics need the outside on +z: orient the shading frame with the geometric
        // normal (front face = outside).
        let frame =
            if matches!(bsdf, HitBsdf::Dielectric(_)) && frame.n.dot(ctx.geometric_normal) < 0.0 {
                frame.flipped()
            } else {
                frame
            };
        SurfaceEvent::Scatter(BsdfAtHit {
            frame,
            bsdf,
            woven: None,
        })
    }

    /// Transmittance of this surface for a shadow ray crossing it along the world direction
    /// `dir`: 0 for opaque surfaces, 1 for null ones. Woven cloth is resolved for the shadow
    /// ray's own direction (parallax for `−dir`): 1 through a yarn gap, 0 on a yarn.
    #[inline]
    pub fn shadow_transmission(&self, ctx: &HitContext, dir: Vec3) -> Vec3 {
        match self {
            Material::Null => Vec3::ONE,
            Material::Woven(m) => {
                let p = mesh_point(ctx);
                // Only whether a yarn lies on the ray: the depth search without building a hit.
                if m.occludes(&p, ctx.frame.to_local(-dir)) {
                    Vec3::ZERO
                } else {
                    Vec3::ONE
                }
            }
            Material::Diffuse { .. }
            | Material::Conductor { .. }
            | Material::Dielectric { .. }
            | Material::ThinDielectric { .. }
            | Material::Emission { .. }
            | Material::ExplicitYarn(_) => Vec3::ZERO,
        }
    }

    /// Radiance emitted towards `ctx.wo`.
    #[inline]
    pub fn emitted(&self, ctx: &HitContext) -> Vec3 {
        match self {
            Material::Emission {
                radiance,
                two_sided,
            } => {
                if *two_sided || ctx.wo.dot(ctx.geometric_normal) > 0.0 {
                    *radiance
                } else {
                    Vec3::ZERO
                }
            }
            _ => Vec3::ZERO,
        }
    }

    /// True when the material can let shadow rays through (then shadow rays walk through the
    /// scene surface by surface instead of using an any-hit occlusion test).
    pub(crate) fn may_transmit_shadow(&self) -> bool {
        matches!(self, Material::Null | Material::Woven(_))
    }

    /// True when the material is an emitter.
    pub(crate) fn is_emissive(&self) -> bool {
        matches!(self, Material::Emission { radiance, .. } if radiance.max_element() > 0.0)
    }
}

/// Whether a roughness is treated as smooth (delta lobes).
pub fn is_smooth(roughness: f32) -> bool {
    roughness < SMOOTH_ALPHA
}

/// The albedo of [`Material::Diffuse`] at `uv`: the reflectance, times the texture if any
/// (shared by [`Material::at_hit`] and the path integrator's per-material vertex).
#[inline(always)]
pub(crate) fn diffuse_albedo(reflectance: Vec3, texture: &Option<Arc<Texture>>, uv: Vec2) -> Vec3 {
    match texture {
        Some(t) => reflectance * t.lookup(uv),
        None => reflectance,
    }
}
