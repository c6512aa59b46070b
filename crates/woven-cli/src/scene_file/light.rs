//! `[[light]]` as written.

use serde::Deserialize;

use super::Opt;

/// `[[light]]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    /// `point`, `spot`, `directional`.
    pub kind: Opt<String>,
    /// Position (point, spot).
    pub position: Opt<[f32; 3]>,
    /// Intensity W/sr (point, spot).
    pub intensity: Opt<[f32; 3]>,
    /// Spot axis or direction towards a directional light.
    pub direction: Opt<[f32; 3]>,
    /// Spot target point (instead of `direction`).
    pub target: Opt<[f32; 3]>,
    /// Spot cone half-angle, degrees.
    pub cone_angle: Opt<f32>,
    /// Spot falloff start, degrees.
    pub falloff_start: Opt<f32>,
    /// Directional irradiance.
    pub irradiance: Opt<[f32; 3]>,
    /// Directional angular radius, degrees.
    pub angular_radius: Opt<f32>,
}
