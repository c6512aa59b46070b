//! `[environment]` as written: one Desc type per kind; `map` and `sky` share how the map is put
//! on the sky ([`MapPlacementDesc`]).

use super::{NoKeys, Opt, Section, declare_kinds, descs};

/// `[environment]`.
pub type EnvironmentDesc = Section<NoKeys, EnvironmentKind>;

descs! {
    /// `kind = "constant"`.
    pub struct ConstantDesc {
        /// Constant radiance.
        pub radiance: Opt<[f32; 3]>,
    }

    /// `kind = "map"`.
    pub struct MapDesc {
        /// Map file (`.hdr`, `.exr`).
        pub path: Opt<String>,
    }

    /// `kind = "sky"`: the procedural sky.
    pub struct SkyDesc {
        /// Zenith radiance.
        pub zenith: Opt<[f32; 3]>,
        /// Horizon radiance.
        pub horizon: Opt<[f32; 3]>,
        /// Ground radiance.
        pub ground: Opt<[f32; 3]>,
        /// Direction towards the sun.
        pub sun_direction: Opt<[f32; 3]>,
        /// Sun radiance.
        pub sun_radiance: Opt<[f32; 3]>,
        /// Sun angular radius, degrees.
        pub sun_size: Opt<f32>,
        /// Map width in texels (height = width / 2).
        pub resolution: Opt<u32>,
    }

    /// How a lat-long map is put on the sky (kinds `map` and `sky`).
    pub struct MapPlacementDesc {
        /// Radiance multiplier.
        pub scale: Opt<f32>,
        /// Rotation about the up axis, degrees.
        pub rotation: Opt<f32>,
        /// World up axis the map's zenith is put on.
        pub up: Opt<[f32; 3]>,
    }
}

declare_kinds! {
    /// The kinds of `[environment]` (`kind` is required).
    pub enum EnvironmentKind in "environment", default None;
    /// The same radiance from every direction.
    Constant(ConstantDesc) = "constant",
    /// A lat-long map read from a file.
    Map(MapDesc, MapPlacementDesc) = "map",
    /// A procedural sky with a sun disc.
    Sky(SkyDesc, MapPlacementDesc) = "sky",
}
