//! `[environment]` as written.

use serde::Deserialize;

use super::Opt;

/// `[environment]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentDesc {
    /// `constant`, `map`, `sky`.
    pub kind: Opt<String>,
    /// Constant radiance.
    pub radiance: Opt<[f32; 3]>,
    /// Map file (`.hdr`, `.exr`).
    pub path: Opt<String>,
    /// Map multiplier.
    pub scale: Opt<f32>,
    /// Rotation about the up axis, degrees.
    pub rotation: Opt<f32>,
    /// World up axis the map's zenith is put on.
    pub up: Opt<[f32; 3]>,
    /// Sky: zenith radiance.
    pub zenith: Opt<[f32; 3]>,
    /// Sky: horizon radiance.
    pub horizon: Opt<[f32; 3]>,
    /// Sky: ground radiance.
    pub ground: Opt<[f32; 3]>,
    /// Sky: direction towards the sun.
    pub sun_direction: Opt<[f32; 3]>,
    /// Sky: sun radiance.
    pub sun_radiance: Opt<[f32; 3]>,
    /// Sky: sun angular radius, degrees.
    pub sun_size: Opt<f32>,
    /// Sky: map width in texels (height = width / 2).
    pub resolution: Opt<u32>,
}
