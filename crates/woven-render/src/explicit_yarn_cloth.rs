//! One cloth as explicit yarn tubes: the swept tubes of [`woven_core::reference`] tessellated
//! into one mesh and one [`Material::ExplicitYarn`] per yarn family.
//!
//! [`ExplicitYarnCloth::new`] builds them from the same [`WovenParams`] as a
//! [`Material::Woven`] cloth and a flat layout ([`ClothLayout`]: the world size of the UV
//! square), so that one cloth can be rendered both ways: the surface model on a
//! `Mesh::rectangle(size_u, size_v, ..)` quad, or the explicit tubes on the same footprint
//! ([`ExplicitYarnCloth::add_to`] with the same transform). How a tube hit is shaded is told in
//! the docs of [`ExplicitYarn`].
//!
//! **Faithful or smooth.** The tubes follow the cloth's own `fibre_detail` switch: on (the
//! default) they carry the surface model's ply and fibre detail — fibre frames and AO from the
//! same lookup at the exact `ψ`, `l` of each hit (KZP*24's yarns, the faithful reference for
//! appearance comparisons); off, they are smooth tubes with the unperturbed frame and no AO,
//! matching the surface model with `fibre_detail = false`.

use std::sync::Arc;

use glam::{Affine3A, Vec2, Vec3};
use woven_core::YarnFamily;
use woven_core::reference::{ReferenceError, TubeMesh, TubeParams, TubeSet};
use woven_core::{ParamError, WovenParams};

use crate::material::{ExplicitYarn, Material};
use crate::mesh::{Mesh, MeshError};
use crate::scene::InstanceId;
use crate::scene_builder::SceneBuilder;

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
    /// Warp material ([`Material::ExplicitYarn`]) for the tubes at [`Self::placement`] (an
    /// identity `to_world`; [`Self::add_to`] moves it with the instance).
    pub warp: Material,
    /// Weft material ([`Material::ExplicitYarn`]), likewise.
    pub weft: Material,
    /// Tube coordinates → the cloth's local frame: the UV origin to the footprint's corner
    /// `(−size_u/2, −size_v/2)`, and the yarn mid-plane to `z = −h0 · (A + max R)`, so that the
    /// surface model's mesh plane (at height `h0`, docs/model.md §3.1, paper §4.1) is `z = 0`.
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
    /// with the two families' appearances (docs/model.md §3.1, §3.3 geometry, paper §4.1; §5.11 shading).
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
        let shared = Arc::new(tubes.clone());
        let material = |family: YarnFamily, fp: &woven_core::FamilyParams| {
            if params.fibre_detail {
                ExplicitYarn::with_fibre_detail(family, fp, shared.clone(), placement)
            } else {
                ExplicitYarn::new(family, &fp.appearance, tubes.radius(family))
            }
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
        let moved = |m: &Material| match m {
            Material::ExplicitYarn(e) => Material::ExplicitYarn(Arc::new(e.moved(to_world))),
            other => other.clone(),
        };
        let wmat = b.add_material(moved(&self.warp));
        let fmat = b.add_material(moved(&self.weft));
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
