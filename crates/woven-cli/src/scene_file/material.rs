//! `[material.<name>]` as written.

use serde::Deserialize;
use toml::Spanned;

use super::{FamilyDesc, Opt, PatternDesc};

/// `[material.<name>]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    /// `diffuse`, `conductor`, `dielectric`, `thin_dielectric`, `emission`, `null`, `woven`.
    pub kind: Opt<String>,
    /// Diffuse reflectance.
    pub albedo: Opt<[f32; 3]>,
    /// Conductor: named metal.
    pub metal: Opt<String>,
    /// Conductor: IOR real part.
    pub eta: Opt<[f32; 3]>,
    /// Conductor: extinction.
    pub k: Opt<[f32; 3]>,
    /// GGX roughness (conductor, dielectric).
    pub roughness: Opt<f32>,
    /// Dielectric IOR.
    pub ior: Opt<f32>,
    /// Emitted radiance.
    pub radiance: Opt<[f32; 3]>,
    /// Emit from both faces.
    pub two_sided: Opt<bool>,
    /// Woven: start from a preset.
    pub preset: Opt<String>,
    /// Woven: the pattern.
    pub pattern: Option<Spanned<PatternDesc>>,
    /// Woven: pattern tiles per UV unit `[u, v]`.
    pub repeat: Opt<[f32; 2]>,
    /// Woven: warp radius (fraction of the spacing).
    pub radius_warp: Opt<f32>,
    /// Woven: weft radius.
    pub radius_weft: Opt<f32>,
    /// Woven: mesh height above the mid-plane (fraction).
    pub h0: Opt<f32>,
    /// Woven: `bracketed`, `fixed_point`, `paper_two_step`, `off`.
    pub parallax: Opt<String>,
    /// Woven: parallax iterations.
    pub parallax_iters: Opt<u32>,
    /// Woven: yarn-top model.
    pub yarn_top: Opt<String>,
    /// Woven: inter-yarn shadowing.
    pub shadowing: Opt<bool>,
    /// Woven: double-layer attenuation.
    pub double_layer: Opt<bool>,
    /// Woven: ply and fibre detail.
    pub fibre_detail: Opt<bool>,
    /// Woven: `normalized`, `additive`.
    pub combine: Opt<String>,
    /// Woven: shadow tolerance.
    pub shadow_eps: Opt<f32>,
    /// Woven: warp family.
    pub warp: Option<Spanned<FamilyDesc>>,
    /// Woven: weft family.
    pub weft: Option<Spanned<FamilyDesc>>,
}
