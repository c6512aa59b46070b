//! The explicit-yarn reference mode (issue "woven model inside the renderer" §3; model.md
//! §5.11, §10.2): the swept tubes of [`woven_core::reference`] tessellated into real triangles
//! in the scene's BVH, shaded by [`ExplicitYarnShading`] (an entry and an exit vertex per yarn
//! crossing, the BYSDF lobes at each, Beer–Lambert attenuation inside).
//!
//! [`ExplicitYarnCloth::new`] builds, from the same [`WovenParams`] as a
//! [`Material::Woven`] cloth and a flat layout ([`ClothLayout`]: the world size of the UV
//! square), one mesh and one [`Material::ExplicitYarn`] per yarn family, so that one cloth can be
//! rendered both ways: the surface model on a `Mesh::rectangle(size_u, size_v, ..)` quad, or the
//! explicit tubes on the same footprint ([`ExplicitYarnCloth::add_to`] with the same transform).
//!
//! ## How a tube hit is shaded
//!
//! * **Frame.** `z` = the interpolated (outward) mesh normal, `y` along the tube
//!   ([`tube_frame`]). The tube direction reaches the hit as `dP/dU`: the meshes built here carry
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

use std::sync::Arc;

use glam::{Affine3A, Vec2, Vec3};
use woven_core::YarnFamily;
use woven_core::reference::ReferenceError;
use woven_core::reference::TubeMesh;
use woven_core::reference::TubeParams;
use woven_core::reference::TubeSet;
use woven_core::reference::shading::ExplicitYarnBsdf;
use woven_core::reference::shading::ExplicitYarnShading;
use woven_core::reference::shading::tube_frame;
use woven_core::{Bsdf, BsdfSample, Frame};
use woven_core::{ParamError, WovenParams};

use crate::error::MeshError;
use crate::material::{HitContext, Material};
use crate::mesh::Mesh;
use crate::scene::{InstanceId, SceneBuilder};

/// The per-family payload of [`Material::ExplicitYarn`]: the family's explicit-yarn shading.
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

/// The BSDF at one tube hit (local tube frame): the woven-core [`ExplicitYarnBsdf`] restricted
/// to directions on which the shading and the geometric normal agree about the side.
#[derive(Clone, Copy, Debug)]
pub struct ExplicitYarnHit<'a> {
    /// The entry/exit BSDF (attenuation already fixed by the segment length).
    pub bsdf: ExplicitYarnBsdf<'a>,
    /// The geometric normal in the local frame.
    pub ng: Vec3,
}

impl ExplicitYarnHit<'_> {
    /// True when `w` lies on the same side of the shading and the geometric normal.
    #[inline]
    fn consistent(&self, w: Vec3) -> bool {
        (w.z > 0.0) == (w.dot(self.ng) > 0.0)
    }
}

impl Bsdf for ExplicitYarnHit<'_> {
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.consistent(wi) {
            self.bsdf.eval(wo, wi)
        } else {
            Vec3::ZERO
        }
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.consistent(wi) {
            self.bsdf.pdf(wo, wi)
        } else {
            0.0
        }
    }

    #[inline]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.bsdf
            .sample(wo, uc, u)
            .filter(|s| self.consistent(s.wi))
    }
}

/// The flat layout of a cloth: the world size of its UV square and the tessellation density
/// of the tubes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClothLayout {
    /// World size of one UV unit along U (`|dP/dU|` of the matching quad, its width).
    pub size_u: f32,
    /// World size of one UV unit along V (its height).
    pub size_v: f32,
    /// Ring intervals along each tube per pattern cell (≥ 1).
    pub segments_along_per_cell: u32,
    /// Vertices per ring (≥ 3; a multiple of 4 keeps the projected width exactly `2R`).
    pub segments_around: u32,
}

impl ClothLayout {
    /// A `size_u × size_v` footprint with 8 rings per cell and 16 vertices per ring.
    pub fn new(size_u: f32, size_v: f32) -> ClothLayout {
        ClothLayout {
            size_u,
            size_v,
            segments_along_per_cell: 8,
            segments_around: 16,
        }
    }
}

/// Why an [`ExplicitYarnCloth`] could not be built.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ExplicitYarnError {
    /// The tiling is not a whole number of pattern tiles (the tubes cover whole tiles).
    FractionalTiles {
        /// `"tiles_u"` or `"tiles_v"`.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// The tube set or its tessellation was refused.
    Reference(ReferenceError),
    /// A family's appearance was refused by the explicit shading.
    Appearance(ParamError),
    /// The render mesh was refused.
    Mesh(MeshError),
}

impl std::fmt::Display for ExplicitYarnError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExplicitYarnError::FractionalTiles { name, value } => write!(
                f,
                "explicit yarns: `{name}` must be a whole number of tiles ≥ 1, got {value}"
            ),
            ExplicitYarnError::Reference(e) => write!(f, "explicit yarns: {e}"),
            ExplicitYarnError::Appearance(e) => write!(f, "explicit yarns: {e}"),
            ExplicitYarnError::Mesh(e) => write!(f, "explicit yarns: {e}"),
        }
    }
}

impl std::error::Error for ExplicitYarnError {}

/// One cloth as explicit tubes: a mesh and a material per family, in the cloth's local frame
/// (the footprint `[−size_u/2, size_u/2] × [−size_v/2, size_v/2]` of `Mesh::rectangle`, normal
/// `+z`, the surface model's mesh plane at `z = 0`).
#[derive(Clone, Debug)]
pub struct ExplicitYarnCloth {
    /// The tube geometry (tube coordinates: origin at the UV origin, yarn mid-plane at `z = 0`).
    pub tubes: TubeSet,
    /// Warp tubes, in the cloth's local frame.
    pub warp_mesh: Mesh,
    /// Weft tubes, in the cloth's local frame.
    pub weft_mesh: Mesh,
    /// Warp material ([`Material::ExplicitYarn`]).
    pub warp: Material,
    /// Weft material ([`Material::ExplicitYarn`]).
    pub weft: Material,
    /// Tube coordinates → the cloth's local frame: the UV origin to the footprint's corner
    /// `(−size_u/2, −size_v/2)`, and the yarn mid-plane to `z = −h0 · (A + max R)`, so that the
    /// surface model's mesh plane (at height `h0`, model.md §3.1) is `z = 0`.
    pub placement: Affine3A,
}

/// A whole number of tiles, or the error.
fn whole_tiles(name: &'static str, value: f32) -> Result<u32, ExplicitYarnError> {
    let r = value.round();
    if value.is_finite() && r >= 1.0 && (value - r).abs() <= 1e-4 * r && r <= u32::MAX as f32 {
        Ok(r as u32)
    } else {
        Err(ExplicitYarnError::FractionalTiles { name, value })
    }
}

impl ExplicitYarnCloth {
    /// The tubes of `params`' pattern, tiling, radii and mesh height over `layout`'s footprint,
    /// with the two families' appearances (model.md §3.1, §3.3 geometry; §5.11 shading).
    pub fn new(
        params: &WovenParams,
        layout: &ClothLayout,
    ) -> Result<ExplicitYarnCloth, ExplicitYarnError> {
        let w = &params.weave;
        let tiles_x = whole_tiles("tiles_u", w.tiles_u)?;
        let tiles_y = whole_tiles("tiles_v", w.tiles_v)?;
        let tp = TubeParams::from_weave(w, layout.size_u, layout.size_v);
        let tubes = TubeSet::new(&w.pattern, tp).map_err(ExplicitYarnError::Reference)?;
        let tm = tubes
            .tessellate(
                tiles_x,
                tiles_y,
                layout.segments_along_per_cell,
                layout.segments_around,
            )
            .map_err(ExplicitYarnError::Reference)?;
        let placement = Affine3A::from_translation(Vec3::new(
            -0.5 * layout.size_u,
            -0.5 * layout.size_v,
            -w.h0 * tubes.half_height(),
        ));
        let warp_mesh = family_mesh(&tm, YarnFamily::Warp, &placement)?;
        let weft_mesh = family_mesh(&tm, YarnFamily::Weft, &placement)?;
        let material = |family: YarnFamily, fp: &woven_core::FamilyParams| {
            ExplicitYarn::new(family, &fp.appearance, tubes.radius(family))
                .map(|m| Material::ExplicitYarn(Arc::new(m)))
                .map_err(ExplicitYarnError::Appearance)
        };
        let warp = material(YarnFamily::Warp, &params.warp)?;
        let weft = material(YarnFamily::Weft, &params.weft)?;
        Ok(ExplicitYarnCloth {
            tubes,
            warp_mesh,
            weft_mesh,
            warp,
            weft,
            placement,
        })
    }

    /// Total triangle count of both meshes.
    pub fn triangle_count(&self) -> usize {
        self.warp_mesh.triangle_count() + self.weft_mesh.triangle_count()
    }

    /// Adds both meshes, both materials and one instance per family with `to_world` (the same
    /// transform as the matching surface-model quad); returns the (warp, weft) instances.
    pub fn add_to(&self, b: &mut SceneBuilder, to_world: Affine3A) -> (InstanceId, InstanceId) {
        let wm = b.add_mesh(self.warp_mesh.clone());
        let fm = b.add_mesh(self.weft_mesh.clone());
        let wmat = b.add_material(self.warp.clone());
        let fmat = b.add_material(self.weft.clone());
        (
            b.add_instance(wm, wmat, to_world),
            b.add_instance(fm, fmat, to_world),
        )
    }
}

/// The render mesh of one family's tubes, moved by `placement`: un-indexed (three corners per
/// triangle) with the tube's vertex normals, and per-corner UVs making `dP/dU` the unit tube
/// tangent projected on the triangle (see the [module docs](self)).
fn family_mesh(
    tm: &TubeMesh,
    family: YarnFamily,
    placement: &Affine3A,
) -> Result<Mesh, ExplicitYarnError> {
    let count = tm.yarn.iter().filter(|(f, _)| *f == family).count();
    let mut positions = Vec::with_capacity(3 * count);
    let mut normals = Vec::with_capacity(3 * count);
    let mut uvs = Vec::with_capacity(3 * count);
    let mut indices = Vec::with_capacity(count);
    for (tri, (f, _)) in tm.indices.iter().zip(&tm.yarn) {
        if *f != family {
            continue;
        }
        let p = tri.map(|i| placement.transform_point3(tm.positions[i as usize]));
        let n = tri.map(|i| placement.transform_vector3(tm.normals[i as usize]));
        let t = tri
            .iter()
            .fold(Vec3::ZERO, |a, &i| a + tm.tangents[i as usize]);
        let ng = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or(Vec3::Z);
        // The tangent in the triangle's plane, and the in-plane perpendicular.
        let tt = placement.transform_vector3(t);
        let tu = (tt - ng * ng.dot(tt))
            .try_normalize()
            .unwrap_or_else(|| ng.any_orthonormal_vector());
        let tv = ng.cross(tu);
        let base = positions.len() as u32;
        for k in 0..3 {
            let d = p[k] - p[0];
            positions.push(p[k]);
            normals.push(n[k]);
            uvs.push(Vec2::new(d.dot(tu), d.dot(tv)));
        }
        indices.push([base, base + 1, base + 2]);
    }
    Mesh::new(positions, Some(normals), Some(uvs), indices).map_err(ExplicitYarnError::Mesh)
}
