//! `[material.<name>]` as written: one Desc type per kind (the woven kind's scene-level keys are
//! in `woven.rs`; its model keys are woven-core's `WovenOverrides`).

use woven_core::WovenOverrides;

use super::{NoKeys, Opt, Section, WovenDesc, declare_kinds, descs};

/// `[material.<name>]`.
pub type MaterialDesc = Section<NoKeys, MaterialKind>;

descs! {
    /// `kind = "diffuse"`.
    pub struct DiffuseDesc {
        /// Reflectance.
        pub albedo: Opt<[f32; 3]>,
    }

    /// `kind = "conductor"`.
    pub struct ConductorDesc {
        /// A named metal.
        pub metal: Opt<String>,
        /// IOR, real part.
        pub eta: Opt<[f32; 3]>,
        /// Extinction.
        pub k: Opt<[f32; 3]>,
        /// GGX roughness.
        pub roughness: Opt<f32>,
    }

    /// `kind = "dielectric"`.
    pub struct DielectricDesc {
        /// IOR.
        pub ior: Opt<f32>,
        /// GGX roughness.
        pub roughness: Opt<f32>,
    }

    /// `kind = "thin_dielectric"`.
    pub struct ThinDielectricDesc {
        /// IOR.
        pub ior: Opt<f32>,
    }

    /// `kind = "emission"`.
    pub struct EmissionDesc {
        /// Emitted radiance.
        pub radiance: Opt<[f32; 3]>,
        /// Emit from both faces.
        pub two_sided: Opt<bool>,
    }
}

declare_kinds! {
    /// The kinds of `[material.<name>]`; `diffuse` when `kind` is left out.
    pub enum MaterialKind in "material", default Some("diffuse");
    /// Lambertian reflection.
    Diffuse(DiffuseDesc) = "diffuse",
    /// A rough or smooth metal.
    Conductor(ConductorDesc) = "conductor",
    /// A rough or smooth glass interface.
    Dielectric(DielectricDesc) = "dielectric",
    /// A thin glass sheet.
    ThinDielectric(ThinDielectricDesc) = "thin_dielectric",
    /// A light-emitting surface.
    Emission(EmissionDesc) = "emission",
    /// Invisible: rays pass through.
    Null(NoKeys) = "null",
    /// The woven-fabric material: where its weave comes from, and the model's parameters.
    Woven(WovenDesc, WovenOverrides) = "woven",
}
