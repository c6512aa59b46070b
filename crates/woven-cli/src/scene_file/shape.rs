//! `[[shape]]` as written.

use serde::Deserialize;

use super::Opt;

/// A number or a 3-vector (`scale = 2` or `scale = [1, 2, 1]`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ScalarOrVec3 {
    /// Uniform.
    Scalar(f32),
    /// Per axis.
    Vec3([f32; 3]),
}

impl ScalarOrVec3 {
    /// As a 3-vector.
    pub fn vec3(self) -> [f32; 3] {
        match self {
            Self::Scalar(s) => [s; 3],
            Self::Vec3(v) => v,
        }
    }
}

/// `[[shape]]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeDesc {
    /// `obj`, `rectangle`, `cuboid`, `sphere`, `cylinder`, `disk`.
    pub kind: Opt<String>,
    /// Material name.
    pub material: Opt<String>,
    /// OBJ path.
    pub path: Opt<String>,
    /// Rectangle `[w, h]` or cuboid `[x, y, z]`.
    pub size: Opt<Vec<f32>>,
    /// Sphere, cylinder, disk radius.
    pub radius: Opt<f32>,
    /// Cylinder height.
    pub height: Opt<f32>,
    /// Tessellation: one number or `[u, v]`.
    pub segments: Opt<Vec<u32>>,
    /// Translation.
    pub translate: Opt<[f32; 3]>,
    /// Rotation, degrees about x, then y, then z.
    pub rotate: Opt<[f32; 3]>,
    /// Scale.
    pub scale: Opt<ScalarOrVec3>,
    /// Replace the mesh's UVs by a planar projection (`xy`, `xz`, `yz`) scaled to `[0, 1]`.
    pub planar_uv: Opt<String>,
}
