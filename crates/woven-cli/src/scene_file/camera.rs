//! `[camera]` as written: the keys every camera has ([`ViewDesc`]) and one Desc type per kind.

use super::{Opt, Section, declare_kinds, descs};

/// `[camera]`.
pub type CameraDesc = Section<ViewDesc, CameraKind>;

descs! {
    /// Where a camera is and where it looks (every kind).
    pub struct ViewDesc {
        /// Eye position.
        pub position: Opt<[f32; 3]>,
        /// Point looked at.
        pub look_at: Opt<[f32; 3]>,
        /// Up direction.
        pub up: Opt<[f32; 3]>,
    }

    /// `kind = "perspective"`.
    pub struct PerspectiveDesc {
        /// Vertical field of view, degrees.
        pub fov: Opt<f32>,
    }

    /// `kind = "thin_lens"`.
    pub struct ThinLensDesc {
        /// Vertical field of view, degrees.
        pub fov: Opt<f32>,
        /// Lens radius.
        pub aperture_radius: Opt<f32>,
        /// Focus distance.
        pub focus_distance: Opt<f32>,
    }

    /// `kind = "orthographic"`.
    pub struct OrthographicDesc {
        /// View height.
        pub height: Opt<f32>,
    }
}

declare_kinds! {
    /// The kinds of `[camera]`; `perspective` when `kind` is left out.
    pub enum CameraKind in "camera", default Some("perspective");
    /// A pinhole camera.
    Perspective(PerspectiveDesc) = "perspective",
    /// A camera with a thin lens (depth of field).
    ThinLens(ThinLensDesc) = "thin_lens",
    /// A parallel projection.
    Orthographic(OrthographicDesc) = "orthographic",
}
