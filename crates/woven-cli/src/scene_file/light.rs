//! `[[light]]` as written: one Desc type per kind.

use super::{NoKeys, Opt, Section, declare_kinds, descs};

/// `[[light]]`.
pub type LightDesc = Section<NoKeys, LightKind>;

descs! {
    /// `kind = "point"`.
    pub struct PointDesc {
        /// Position.
        pub position: Opt<[f32; 3]>,
        /// Intensity, W/sr.
        pub intensity: Opt<[f32; 3]>,
    }

    /// `kind = "spot"`.
    pub struct SpotDesc {
        /// Position.
        pub position: Opt<[f32; 3]>,
        /// Intensity on the axis, W/sr.
        pub intensity: Opt<[f32; 3]>,
        /// Axis direction.
        pub direction: Opt<[f32; 3]>,
        /// Point on the axis (instead of `direction`).
        pub target: Opt<[f32; 3]>,
        /// Cone half-angle, degrees.
        pub cone_angle: Opt<f32>,
        /// Falloff start, degrees.
        pub falloff_start: Opt<f32>,
    }

    /// `kind = "directional"`.
    pub struct DirectionalDesc {
        /// Direction towards the light.
        pub direction: Opt<[f32; 3]>,
        /// Irradiance.
        pub irradiance: Opt<[f32; 3]>,
        /// Angular radius, degrees.
        pub angular_radius: Opt<f32>,
    }
}

declare_kinds! {
    /// The kinds of `[[light]]` (`kind` is required).
    pub enum LightKind in "light", default None;
    /// A point light.
    Point(PointDesc) = "point",
    /// A spot light.
    Spot(SpotDesc) = "spot",
    /// A distant light (a sun).
    Directional(DirectionalDesc) = "directional",
}
