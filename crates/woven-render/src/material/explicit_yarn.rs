//! The explicit-yarn reference material (docs/model.md §5.11, §10.2): the swept tubes of
//! [`woven_core::reference`] tessellated into real triangles in the scene's BVH, shaded by
//! [`ExplicitYarnShading`] (an entry and an exit vertex per yarn crossing, the BYSDF lobes at
//! each, Beer–Lambert attenuation inside). The tube meshes and their materials are built by
//! `explicit_yarn_cloth`.
//!
//! ## How a tube hit is shaded
//!
//! * **Frame.** Smooth tubes: `z` = the interpolated (outward) mesh normal, `y` along the tube
//!   ([`tube_frame`]). The tube direction reaches the hit as `dP/dU`: the tube meshes carry
//!   per-corner UVs chosen so that each triangle's `dP/dU` is the unit tube tangent projected on
//!   the triangle (the UVs mean nothing else), so the tangent follows any instance transform
//!   without a mesh channel of its own. Faithful tubes (with fibre detail): the hit point is
//!   taken back to tube coordinates, its exact angle `ψ` and arc length `l` found from the
//!   centreline ([`TubeSet::tube_point`]), and the surface model's fibre lookup gives the frame
//!   (`z` = the perturbed fibre normal, `y` along the fibre) and the AO factor on the body lobes
//!   ([`ExplicitYarnShading::fibre_at`]).
//! * **Entry or exit.** The side of `wo` decides ([`ExplicitYarnShading`] module docs): outside
//!   (`wo · n > 0`) an entry vertex, inside an exit vertex attenuated over `ctx.t`, the length of
//!   the ray segment that ends at the hit (the previous vertex was the entry, or an internal
//!   reflection, on the same tube). Where the shading normal (interpolated or fibre) and the
//!   geometric normal disagree on the side of `wo`, the frame falls back to the interpolated
//!   normal, then to the geometric one, so that the vertex type is the ray's.
//! * **Consistent sides.** The integrator offsets the next ray origin along the *geometric*
//!   normal, to the side of the new direction. A lobe's direction that lands on the wrong side
//!   of the wall (a reflection into the tube, a refraction that stays outside) is mirrored
//!   across the wall's plane by [`ExplicitYarnHit`], so a refraction always continues inside
//!   and a reflection outside, with no energy lost and `sample`/`pdf`/`eval` consistent.
//! * **Shadow rays** are blocked by the tubes (`shadow_transmission` 0): light reaches the
//!   inside of a yarn only through a BSDF-sampled refraction, never by next-event estimation
//!   (a shadow ray towards `wi · n_g < 0` starts inside and meets the wall).
//!
//! Limitations (as in [`woven_core::reference::shading`]): no nested-medium tracking where
//! tubes interpenetrate; caps are shaded as tube walls.

use std::sync::Arc;

use glam::{Affine3A, Mat3A, Vec3};
use woven_core::Frame;
use woven_core::ParamError;
use woven_core::YarnFamily;
use woven_core::reference::TubeSet;
use woven_core::reference::shading::{ExplicitYarnShading, tube_frame};

use crate::bsdf::ExplicitYarnHit;
use crate::hit::HitContext;

/// Where the tubes are: their geometry and the maps between tube coordinates and world.
#[derive(Clone, Debug)]
struct Placement {
    tubes: Arc<TubeSet>,
    /// Tube coordinates → world.
    tube_to_world: Affine3A,
    /// World → tube coordinates (points).
    world_to_tube: Affine3A,
    /// Tube → world for tangents (the linear part) and for normals (its inverse transpose).
    tangent_to_world: Mat3A,
    normal_to_world: Mat3A,
}

impl Placement {
    fn new(tubes: Arc<TubeSet>, tube_to_world: Affine3A) -> Placement {
        let world_to_tube = tube_to_world.inverse();
        Placement {
            tubes,
            tube_to_world,
            world_to_tube,
            tangent_to_world: tube_to_world.matrix3,
            normal_to_world: world_to_tube.matrix3.transpose(),
        }
    }
}

impl PartialEq for Placement {
    fn eq(&self, o: &Placement) -> bool {
        Arc::ptr_eq(&self.tubes, &o.tubes) && self.tube_to_world == o.tube_to_world
    }
}

/// The per-family payload of the explicit-yarn material: the family's explicit-yarn shading
/// and, for the faithful reference, where its tubes are.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitYarn {
    /// Which family the tubes carrying this material belong to.
    pub family: YarnFamily,
    shading: ExplicitYarnShading,
    /// Tube geometry and placement (present with fibre detail: the hit's `ψ` and `l` are
    /// recomputed from the centreline).
    placement: Option<Placement>,
}

impl ExplicitYarn {
    /// The shading of `family`'s tubes (radius in world units) from the family's appearance
    /// (see [`ExplicitYarnShading::new`] for the parameters used and the checks): smooth
    /// tubes, no ply or fibre detail.
    pub fn new(
        family: YarnFamily,
        appearance: &woven_core::YarnAppearance,
        radius: f32,
    ) -> Result<ExplicitYarn, ParamError> {
        Ok(ExplicitYarn {
            family,
            shading: ExplicitYarnShading::new(appearance, radius)?,
            placement: None,
        })
    }

    /// The faithful reference: `family`'s tubes in `tubes`, placed in the world by
    /// `tube_to_world` (a similarity: rotation, uniform scale, translation; the frame is
    /// re-orthonormalised for others), with the family's ply and fibre detail
    /// ([`ExplicitYarnShading::with_fibre_detail`]).
    pub fn with_fibre_detail(
        family: YarnFamily,
        params: &woven_core::FamilyParams,
        tubes: Arc<TubeSet>,
        tube_to_world: Affine3A,
    ) -> Result<ExplicitYarn, ParamError> {
        let shading = ExplicitYarnShading::with_fibre_detail(
            &params.appearance,
            &params.fibre,
            tubes.radius(family),
        )?;
        Ok(ExplicitYarn {
            family,
            shading,
            placement: Some(Placement::new(tubes, tube_to_world)),
        })
    }

    /// This material for tubes moved by `to_world` on top of their placement (the same
    /// material when it has none).
    pub fn moved(&self, to_world: Affine3A) -> ExplicitYarn {
        let mut m = self.clone();
        if let Some(p) = &self.placement {
            let tube_to_world = to_world * p.tube_to_world;
            m.placement = Some(Placement::new(p.tubes.clone(), tube_to_world));
        }
        m
    }

    /// The woven-core shading.
    pub fn shading(&self) -> &ExplicitYarnShading {
        &self.shading
    }

    /// The BSDF and its local frame at a tube hit (see the [module docs](self)).
    #[inline]
    pub(crate) fn at_hit(&self, ctx: &HitContext) -> (Frame, ExplicitYarnHit<'_>) {
        let ng = ctx.geometric_normal;
        let ns = ctx.frame.n;
        let same_side = |n: Vec3| (ctx.wo.dot(n) > 0.0) == (ctx.wo.dot(ng) > 0.0);
        // The side of `wo` must be the same for the frame and for the ray.
        let n = if same_side(ns) { ns } else { ng };
        let mut frame = tube_frame(n, ctx.dpdu);
        let mut bsdf = self.shading.at(ctx.t);
        if let Some(p) = &self.placement {
            let q = p.world_to_tube.transform_point3(ctx.position);
            if let Some(tp) = p.tubes.tube_point(self.family, q) {
                let fs = self.shading.fibre_at(&p.tubes, &tp);
                bsdf = bsdf.with_ao(fs.ao);
                let nf = (p.normal_to_world * fs.frame.n).normalize_or_zero();
                if nf != Vec3::ZERO && same_side(nf) {
                    frame = tube_frame(nf, p.tangent_to_world * fs.frame.b);
                }
            }
        }
        (
            frame,
            ExplicitYarnHit {
                bsdf,
                ng: frame.to_local(ng),
            },
        )
    }
}
