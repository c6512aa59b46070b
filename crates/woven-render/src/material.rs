//! Materials (a closed enum) and the per-hit material evaluation: the hook through which the
//! woven material plugs into a path tracer (docs/model.md §9).
//!
//! Per path vertex a material gives a [`SurfaceEvent`] ([`Material::at_hit`]):
//! - [`SurfaceEvent::Scatter`]: a BSDF in the local shading frame plus a per-vertex
//!   multiplicative reflection shadow factor ([`BsdfAtHit::shadow_factor`]) applied to both the
//!   light sample and the BSDF-sampled direction (so MIS combines estimators of one integrand;
//!   the woven inter-yarn shadow plugs in there: docs/model.md §8, paper §5.3, §6.3);
//! - [`SurfaceEvent::Null`]: the ray continues unchanged; not a bounce (woven yarn gaps, delta
//!   transmission: docs/model.md §9 step 2); a renderer caps how many a path may cross;
//! - [`SurfaceEvent::Absorb`]: the path ends here (after adding [`Material::emitted`]).
//!
//! Shadow rays call [`Material::shadow_transmission`] at every surface they cross: 0 for opaque
//! surfaces, 1 for null ones. A material that returns `Null` with some probability must return
//! the same probability (or weight) here, so that light reaching a point through it is counted
//! once by next-event estimation and not again by the unchanged continuing ray.

use std::sync::Arc;

use glam::Vec3;
use woven_core::Frame;
use woven_core::MeshPoint;
use woven_core::WovenMaterial;

mod explicit_yarn;
mod metal;

pub use explicit_yarn::ExplicitYarn;
pub use metal::Metal;

use crate::bsdf::HitBsdf;
use crate::hit::HitContext;
use crate::texture::Texture;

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
    /// [`ExplicitYarn`]): entry and exit vertices on the tube, the BYSDF lobes at each,
    /// Beer–Lambert attenuation over the segment inside (docs/model.md §5.11). Opaque to shadow
    /// rays. Needs the tube meshes of an `ExplicitYarnCloth` (their `dP/dU` is the tube
    /// direction).
    ExplicitYarn(Arc<ExplicitYarn>),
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
    /// material but the woven one, whose inter-yarn shadow test (docs/model.md §8, paper §6.3) runs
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

const _: () = assert!(std::mem::size_of::<SurfaceEvent>() <= 432);

/// The surface event of material `$material` at hit context `$ctx`, written once for
/// [`Material::at_hit`] and the path integrator: it evaluates `$scatter!(Variant, bsdf, frame,
/// woven)` for a scattering vertex (`HitBsdf::Variant(bsdf)` in the local shading `frame`,
/// `woven` as in [`BsdfAtHit::woven`]), `$null!(gap)` for a null event (`gap`: a woven yarn
/// gap) and `$absorb!()` for an emitter. A macro rather than a function returning a
/// [`SurfaceEvent`], so that each arm hands its BSDF to the caller with its type known (the
/// integrator compiles its vertex code per BSDF type) and no event is built in memory and matched
/// a second time.
macro_rules! surface_event {
    ($material:expr, $ctx:expr, $scatter:ident, $null:ident, $absorb:ident) => {{
        use woven_core::Resolved;
        use $crate::bsdf::{ConductorBsdf, DielectricBsdf, ThinDielectricBsdf};
        use $crate::material::Material;
        let ctx: &$crate::hit::HitContext = $ctx;
        let frame = ctx.frame;
        match $material {
            Material::Diffuse {
                reflectance,
                texture,
            } => {
                let albedo = match texture {
                    Some(t) => *reflectance * t.lookup(ctx.uv),
                    None => *reflectance,
                };
                $scatter!(Lambert, woven_core::Lambert { albedo }, frame, None)
            }
            Material::Conductor { eta, k, roughness } => $scatter!(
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
                // Dielectrics need the outside on +z: the shading frame is oriented with the
                // geometric normal (front face = outside).
                let frame = if frame.n.dot(ctx.geometric_normal) < 0.0 {
                    frame.flipped()
                } else {
                    frame
                };
                $scatter!(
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
                $scatter!(
                    ThinDielectric,
                    ThinDielectricBsdf { eta: *ior },
                    frame,
                    None
                )
            }
            Material::Emission { .. } => $absorb!(),
            Material::Null => $null!(false),
            Material::Woven(m) => {
                let p = ctx.mesh_point();
                match m.resolve(&p, frame.to_local(ctx.wo)) {
                    Resolved::Gap => $null!(true),
                    Resolved::Yarn(y) => $scatter!(Woven, y, frame, Some((&**m, p))),
                }
            }
            Material::ExplicitYarn(m) => {
                let (frame, bsdf) = m.at_hit(ctx);
                $scatter!(ExplicitYarn, bsdf, frame, None)
            }
        }
    }};
}
pub(crate) use surface_event;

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
    #[inline(always)]
    pub fn at_hit(&self, ctx: &HitContext) -> SurfaceEvent<'_> {
        macro_rules! scatter {
            ($variant:ident, $bsdf:expr, $frame:expr, $woven:expr) => {
                SurfaceEvent::Scatter(BsdfAtHit {
                    frame: $frame,
                    bsdf: HitBsdf::$variant($bsdf),
                    woven: $woven,
                })
            };
        }
        macro_rules! null {
            ($gap:expr) => {
                SurfaceEvent::Null
            };
        }
        macro_rules! absorb {
            () => {
                SurfaceEvent::Absorb
            };
        }
        surface_event!(self, ctx, scatter, null, absorb)
    }

    /// Transmittance of this surface for a shadow ray crossing it along the world direction
    /// `dir`: 0 for opaque surfaces, 1 for null ones. Woven cloth is resolved for the shadow
    /// ray's own direction (parallax for `−dir`): 1 through a yarn gap, 0 on a yarn.
    #[inline]
    pub fn shadow_transmission(&self, ctx: &HitContext, dir: Vec3) -> Vec3 {
        match self {
            Material::Null => Vec3::ONE,
            Material::Woven(m) => {
                let p = ctx.mesh_point();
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
