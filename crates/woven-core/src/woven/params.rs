//! What a `WovenMaterial` is built from: the weave geometry and both families'
//! appearance and fibre detail, the lobe combination, the toggles and the per-yarn tints.

use crate::bysdf::params::CombineMode;

use crate::bysdf::params::YarnAppearance;
use crate::fibre::detail::FibreParams;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::WeavePattern;
use alloc::vec::Vec;
use glam::Vec3;

/// Appearance and fibre detail of one yarn family.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FamilyParams {
    /// The four lobes' parameters.
    pub appearance: YarnAppearance,
    /// Ply/fibre cross-sections and twist.
    pub fibre: FibreParams,
    /// The family's colour as a reflectance (linear RGB, each channel in `[0, 1]`): when given,
    /// the body albedos `appearance.body_reflection` and `appearance.body_transmission` are
    /// replaced, when the material is built, by the albedo for which the family's
    /// directional-hemispherical reflectance at normal view is this colour (docs/model.md §13;
    /// `WovenMaterial::colour_fit` reports the fit and the reachable range). `None` (the
    /// default): the albedos are used as given.
    pub colour: Option<Vec3>,
}

/// Everything a `WovenMaterial` is built from.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(default = "WovenParams::deserialize_default", deny_unknown_fields)
)]
pub struct WovenParams {
    /// Pattern, tiling, radii, mesh height, parallax mode, yarn-top model, shadow tolerance
    /// (`parallax: ParallaxMode::Off` turns parallax off).
    pub weave: WeaveParams,
    /// Warp yarns.
    pub warp: FamilyParams,
    /// Weft yarns.
    pub weft: FamilyParams,
    /// Lobe combination (docs/model.md §5.8); default [`CombineMode::Normalized`].
    pub combine: CombineMode,
    /// Inter-yarn shadowing (docs/model.md §8); default on.
    pub shadowing: bool,
    /// Double layer (docs/model.md §6): on = the hit yarn's `τ` times the other family's where it is
    /// present; off = the hit yarn's `τ` only. Default on.
    pub double_layer: bool,
    /// Ply and fibre detail (docs/model.md §4); off = the smooth cylinder frame, AO 1. Default on.
    pub fibre_detail: bool,
    /// The multiple-scattering lobe (docs/model.md §5.12): the light the double layer takes out
    /// of the forward lobes, returned after it meets the crossing yarn. Off = the paper's
    /// single-vertex model. Default off.
    pub multiple_scattering: bool,
    /// Per-yarn tints of the warp's body lobes (empty = none, the default): warp yarn `id`
    /// takes entry `id.rem_euclid(len)`, so a table as long as the pattern tile repeats with
    /// it. Each channel in `[0, 1]` scales the body albedo of `f_x^B` and `f_y^B` relative to
    /// the family colour (a linear scale, so energy safety is kept; the dipole's angular shape
    /// stays that of the family colour, an approximation). At most [`MAX_TINTS`] entries.
    pub warp_tints: Vec<Vec3>,
    /// Per-yarn tints of the weft's body lobes (as [`WovenParams::warp_tints`]).
    pub weft_tints: Vec<Vec3>,
}

/// Maximum length of a per-yarn tint table ([`WovenParams::warp_tints`]).
pub const MAX_TINTS: usize = 65536;

impl WovenParams {
    /// Defaults for a pattern and tiling: both families [`FamilyParams::default`], everything on.
    pub fn new(pattern: WeavePattern, tiles_u: f32, tiles_v: f32) -> WovenParams {
        WovenParams {
            weave: WeaveParams::new(pattern, tiles_u, tiles_v),
            warp: FamilyParams::default(),
            weft: FamilyParams::default(),
            combine: CombineMode::Normalized,
            shadowing: true,
            double_layer: true,
            fibre_detail: true,
            multiple_scattering: false,
            warp_tints: Vec::new(),
            weft_tints: Vec::new(),
        }
    }

    /// What a material file leaves out: the defaults of a plain weave at one pattern tile per UV
    /// unit (`WovenParams::new(WeavePattern::plain(), 1, 1)`).
    #[cfg(feature = "serde")]
    fn deserialize_default() -> Self {
        WovenParams::new(WeavePattern::plain(), 1.0, 1.0)
    }
}
