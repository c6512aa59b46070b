//! Named material presets ([`Preset`]) and where each of their numbers comes from.

use super::params::{FamilyParams, WovenParams};
use crate::bysdf::params::YarnAppearance;
use crate::fibre::detail::FibreParams;
use crate::fibre::xsection::Generator;
use crate::weave::pattern::{Face, WeavePattern};
use glam::{Vec2, Vec3};

impl WovenParams {
    /// A named preset (see [`Preset`] for where each number comes from).
    pub fn preset(p: Preset, tiles_u: f32, tiles_v: f32) -> WovenParams {
        let ring = |count, radius: Option<f32>| Generator::Ring {
            count,
            radius,
            jitter: 0.0,
            seed: 1,
        };
        match p {
            Preset::Paper => WovenParams::new(WeavePattern::plain(), tiles_u, tiles_v),
            Preset::CottonPlain => {
                let rho = Vec3::new(0.8, 0.78, 0.72);
                let app = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.5, 0.5),
                    trans_colour: rho,
                    body_reflection: rho,
                    body_transmission: rho,
                    beta: 0.2,
                    m_r: 0.7,
                    ..YarnAppearance::default()
                };
                let fibre = FibreParams {
                    fibres: Generator::DartThrowing {
                        count: 120,
                        packing: 0.35,
                        seed: 11,
                    },
                    fibre_twist_r: 0.42,
                    ao_rays: 256,
                    ..FibreParams::default()
                };
                let fam = FamilyParams {
                    appearance: app,
                    fibre,
                    colour: None,
                };
                WovenParams {
                    warp: fam,
                    weft: fam,
                    ..WovenParams::new(WeavePattern::plain(), tiles_u, tiles_v)
                }
            }
            Preset::SilkSatin => {
                let rho = Vec3::new(0.8, 0.05, 0.1);
                let app = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.2, 0.3),
                    trans_colour: rho,
                    body_reflection: rho,
                    body_transmission: rho,
                    sigma_body_r: 0.6,
                    beta: 0.5,
                    m_r: 0.6,
                    ..YarnAppearance::default()
                };
                let fibre = FibreParams {
                    fibre_twist_r: 0.0,
                    ..FibreParams::default()
                };
                let fam = FamilyParams {
                    appearance: app,
                    fibre,
                    colour: None,
                };
                let pat =
                    WeavePattern::satin(5, 2, Face::Warp).unwrap_or_else(|_| WeavePattern::plain());
                WovenParams {
                    warp: fam,
                    weft: fam,
                    ..WovenParams::new(pat, tiles_u, tiles_v)
                }
            }
            Preset::PolyesterTwill => {
                let rho = Vec3::splat(0.7);
                let app = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.4, 0.4),
                    trans_colour: rho,
                    body_reflection: rho,
                    body_transmission: rho,
                    beta: 0.35,
                    m_r: 0.6,
                    ..YarnAppearance::default()
                };
                let fibre = FibreParams {
                    fibres: ring(40, None),
                    fibre_twist_r: 1.4,
                    ..FibreParams::default()
                };
                let fam = FamilyParams {
                    appearance: app,
                    fibre,
                    colour: None,
                };
                let pat = WeavePattern::twill(2, 2, 1, Face::Warp)
                    .unwrap_or_else(|_| WeavePattern::plain());
                WovenParams {
                    warp: fam,
                    weft: fam,
                    ..WovenParams::new(pat, tiles_u, tiles_v)
                }
            }
            Preset::DenimTwill => {
                let indigo = Vec3::new(0.05, 0.09, 0.28);
                let ecru = Vec3::new(0.8, 0.78, 0.7);
                let base = YarnAppearance {
                    spec_colour: Vec3::ONE,
                    spec_roughness: Vec2::new(0.5, 0.5),
                    beta: 0.2,
                    m_r: 0.7,
                    ..YarnAppearance::default()
                };
                let warp = FamilyParams {
                    appearance: YarnAppearance {
                        trans_colour: indigo,
                        body_reflection: indigo,
                        body_transmission: indigo,
                        ..base
                    },
                    fibre: FibreParams::default(),
                    colour: None,
                };
                let weft = FamilyParams {
                    appearance: YarnAppearance {
                        trans_colour: ecru,
                        body_reflection: ecru,
                        body_transmission: ecru,
                        ..base
                    },
                    fibre: FibreParams::default(),
                    colour: None,
                };
                let pat = WeavePattern::twill(3, 1, 1, Face::Warp)
                    .unwrap_or_else(|_| WeavePattern::plain());
                WovenParams {
                    warp,
                    weft,
                    ..WovenParams::new(pat, tiles_u, tiles_v)
                }
            }
        }
    }
}

/// Named starting points. Provenance (\[C\] = KZP*24 code values, docs/model.md §2/§4.1; \[N\] = SM24
/// presets, docs/model.md §4.1; ours = chosen by us, tuned only by the albedo budget in
/// `woven/tests/white_furnace.rs`, not against photographs):
///
/// Common to all four (ours, for the energy-normalised mode): `k_Sx = 1` (a dielectric's
/// Fresnel already sets the highlight strength; the code's 0.175 / 0.875 were weights of its
/// additive mode), `k_Sy = ρ` (light crossing the fibres takes the dye's colour; the code's 0.1
/// made the specular share of the energy mostly absorbed), and `β`, `m_r` per fabric so that a
/// light-coloured cloth keeps most of its body colour (measured white-light albedo at 53°
/// elevation, in `woven_energy.rs`). The AO floors (0.6 / 0.5 \[C\]) and `σ_B R = 0.6` \[C\] stay.
///
/// * `CottonPlain`: plain weave; `f_x^S` roughness 0.5/0.5 [C, basket scene]; matte: `β = 0.2`,
///   `m_r = 0.7` (ours); body albedo (0.8, 0.78, 0.72) ours; fibres by dart throwing at packing
///   0.35 [N, cotton], 120 fibres (ours; \[N\] has 600, above our 255 cap), fibre twist
///   `k_f R = 0.42` from \[N\]'s `α = 0.06` (`k_f R_p = πα`, `R_p = 0.45 R`); AO with 256 rays
///   (ours, bake cost).
/// * `SilkSatin`: 5-harness warp-faced satin; `f_x^S` roughness 0.2/0.3 [C, satin]; glossy:
///   `β = 0.5`, `m_r = 0.6` (ours); `σ_B R = 0.6` [C, satin 0.3 per code unit]; body albedo
///   (0.8, 0.05, 0.1) ours (the code's satin uses (1, 0, 0)); no fibre twist (\[N\] silk `α = 0`).
/// * `PolyesterTwill`: 2/2 twill; roughness 0.4/0.4 [C, knit]; body albedo 0.7 grey [N, polyester
///   R colour]; `β = 0.35`, `m_r = 0.6` (ours); fibre twist `k_f R = 1.4` from \[N\]'s `α = 0.2`.
/// * `DenimTwill`: 3/1 warp-faced twill; indigo warp (0.05, 0.09, 0.28) and ecru weft
///   (0.8, 0.78, 0.7), both ours; specular and splits as `CottonPlain`.
///
/// All other values are the [`YarnAppearance`] / [`FibreParams`] defaults (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Preset {
    /// The paper's own parameter values: every [`YarnAppearance`] and [`FibreParams`] default
    /// (the KZP*24 code's satin values, body albedo `(0.045, 0.015, 0)`, docs/model.md §5) on a
    /// plain weave, the albedos used as given (no colour fit); the same as
    /// [`WovenParams::new`] with a plain pattern.
    Paper,
    /// Cotton, plain weave.
    CottonPlain,
    /// Silk, 5-harness satin.
    SilkSatin,
    /// Polyester, 2/2 twill.
    PolyesterTwill,
    /// Denim-like 3/1 twill, indigo warp, ecru weft.
    DenimTwill,
}
