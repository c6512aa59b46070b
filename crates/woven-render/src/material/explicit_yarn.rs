//! The explicit-yarn reference material (docs/model.md §5.11, §10.2): the swept tubes of
//! [`woven_core::reference`] tessellated into real triangles in the scene's BVH, shaded by
//! [`ExplicitYarnShading`] (an entry and an exit vertex per yarn crossing, the BYSDF lobes at
//! each, Beer–Lambert attenuation inside). The tube meshes and their materials are built by
//! `explicit_yarn_cloth`.
//!
//! ## How a tube hit is shaded
//!
//! * **Frame.** `z` = the interpolated (outward) mesh normal, `y` along the tube
//!   ([`tube_frame`]). The tube direction reaches the hit as `dP/dU`: the tube meshes carry
//!   per-corner UVs chosen so that each triangle's `dP/dU` is the unit tube tangent projected on
//!   the triangle (the UVs mean nothing else), so the tangent follows any instance transform
//!   without a mesh channel of its own.
//! * **Entry or exit.** The side of `wo` decides ([`ExplicitYarnShading`] module docs): outside
//!   (`wo · n > 0`) an entry vertex, inside an exit vertex attenuated over `ctx.t`, the length of
//!   the ray segment that ends at the hit (the previous vertex was the entry, or an internal
//!   reflection, on the same tube). Where the interpolated and the geometric normal disagree on
//!   the side of `wo`, the geometric normal is used for the frame.
//! * **Consistent sides.** The integrator offsets the next ray origin along the *geometric*
//!   normal, to the side of the new direction; a refracted or internally reflected direction
//!   (`wi_z < 0`) therefore continues inside the tube exactly when the geometric normal agrees.
//!   [`ExplicitYarnHit`] gives 0 (and `sample` no direction) for a `wi` on which the two normals
//!   disagree, so no path crosses a wall the wrong way (the usual shading-normal leak guard; it
//!   loses a little energy at grazing angles, of the order of the tessellation's normal error).
//! * **Shadow rays** are blocked by the tubes (`shadow_transmission` 0): light reaches the
//!   inside of a yarn only through a BSDF-sampled refraction, never by next-event estimation
//!   (a shadow ray towards `wi_z < 0` starts inside and meets the wall).
//!
//! Limitations (as in [`woven_core::reference::shading`]): no nested-medium tracking where
//! tubes interpenetrate; caps are shaded as tube walls.

use woven_core::Frame;
use woven_core::ParamError;
use woven_core::YarnFamily;
use woven_core::reference::shading::{ExplicitYarnShading, tube_frame};

use crate::bsdf::ExplicitYarnHit;
use crate::hit::HitContext;

/// The per-family payload of the explicit-yarn material: the family's explicit-yarn shading.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitYarn {
    /// Which family the tubes carrying this material belong to.
    pub family: YarnFamily,
    shading: ExplicitYarnShading,
}

impl ExplicitYarn {
    /// The shading of `family`'s tubes (radius in world units) from the family's appearance
    /// (see [`ExplicitYarnShading::new`] for the parameters used and the checks).
    pub fn new(
        family: YarnFamily,
        appearance: &woven_core::YarnAppearance,
        radius: f32,
    ) -> Result<ExplicitYarn, ParamError> {
        Ok(ExplicitYarn {
            family,
            shading: ExplicitYarnShading::new(appearance, radius)?,
        })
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
        // The side of `wo` must be the same for the frame and for the ray.
        let n = if (ctx.wo.dot(ns) > 0.0) == (ctx.wo.dot(ng) > 0.0) {
            ns
        } else {
            ng
        };
        let frame = tube_frame(n, ctx.dpdu);
        (
            frame,
            ExplicitYarnHit {
                bsdf: self.shading.at(ctx.t),
                ng: frame.to_local(ng),
            },
        )
    }
}
