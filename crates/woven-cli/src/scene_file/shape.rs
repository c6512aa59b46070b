//! `[[shape]]` as written: the keys every shape has ([`InstanceDesc`]) and one Desc type per kind.

use serde::Deserialize;

use super::{Opt, Section, declare_kinds, descs};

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
pub type ShapeDesc = Section<InstanceDesc, ShapeKind>;

descs! {
    /// What every shape has: its material, its placement in the world, and the UV override.
    pub struct InstanceDesc {
        /// Material name.
        pub material: Opt<String>,
        /// Translation.
        pub translate: Opt<[f32; 3]>,
        /// Rotation, degrees about x, then y, then z.
        pub rotate: Opt<[f32; 3]>,
        /// Scale.
        pub scale: Opt<ScalarOrVec3>,
        /// Replace the mesh's UVs by a planar projection (`xy`, `xz`, `yz`) scaled to `[0, 1]`.
        pub planar_uv: Opt<String>,
    }

    /// `kind = "obj"`.
    pub struct ObjDesc {
        /// OBJ path.
        pub path: Opt<String>,
        /// The OBJ's `usemtl` names mapped to scene material names.
        pub materials: Opt<std::collections::BTreeMap<String, toml::Spanned<String>>>,
    }

    /// `kind = "rectangle"`.
    pub struct RectangleDesc {
        /// `[w, h]`.
        pub size: Opt<Vec<f32>>,
        /// Tessellation: one number or `[u, v]`.
        pub segments: Opt<Vec<u32>>,
    }

    /// `kind = "cuboid"`.
    pub struct CuboidDesc {
        /// `[x, y, z]`.
        pub size: Opt<Vec<f32>>,
    }

    /// `kind = "sphere"`.
    pub struct SphereDesc {
        /// Radius.
        pub radius: Opt<f32>,
        /// Tessellation: one number or `[u, v]`.
        pub segments: Opt<Vec<u32>>,
    }

    /// `kind = "cylinder"`.
    pub struct CylinderDesc {
        /// Radius.
        pub radius: Opt<f32>,
        /// Height.
        pub height: Opt<f32>,
        /// Tessellation: one number or `[u, v]` (`u` is used).
        pub segments: Opt<Vec<u32>>,
    }

    /// `kind = "disk"`.
    pub struct DiskDesc {
        /// Radius.
        pub radius: Opt<f32>,
        /// Tessellation: one number or `[u, v]` (`u` is used).
        pub segments: Opt<Vec<u32>>,
    }
}

declare_kinds! {
    /// The kinds of `[[shape]]` (`kind` is required).
    pub enum ShapeKind in "shape", default None;
    /// A mesh read from an OBJ file.
    Obj(ObjDesc) = "obj",
    /// A rectangle in the xy plane.
    Rectangle(RectangleDesc) = "rectangle",
    /// An axis-aligned box.
    Cuboid(CuboidDesc) = "cuboid",
    /// A UV sphere.
    Sphere(SphereDesc) = "sphere",
    /// An open cylinder along z.
    Cylinder(CylinderDesc) = "cylinder",
    /// A disk in the xy plane.
    Disk(DiskDesc) = "disk",
}
