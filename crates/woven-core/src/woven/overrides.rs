//! Overrides of a material's parameters in the flat form a scene file writes them
//! ([`WovenOverrides`], [`FamilyOverrides`]): every field optional, each one a key of the scene
//! format's woven material (docs/scene-format.md), applied on top of the [`WovenParams`] a
//! material starts from (a preset's, or the defaults), with the key's range checked here.
//!
//! The scene form differs from [`WovenParams`]' own (the material-file form) where a user thinks
//! of one value and the model holds several: `parallax` names the solver and `parallax_iters`
//! its iterations; a family's `colour` is the reflectance the body albedos are solved for; `plies` and `fibres` are counts of
//! a touching ring; `texture_precision` picks the storage without its bit widths. Fields the
//! scene format does not expose (texture resolution, AO rays, seeds, tints) keep the starting
//! values.

use glam::{Vec2, Vec3};

use super::params::{FamilyParams, WovenParams};
use crate::bysdf::params::{CombineMode, MIN_ROUGHNESS};
use crate::error::ParamError;
use crate::fibre::detail::TexturePrecision;
use crate::fibre::xsection::{AoModel, Generator};
use crate::weave::hit::YarnFamily;
use crate::weave::params::{ParallaxMode, TwoStepReading, YarnTop};
use alloc::vec::Vec;

/// Model parameters to override, as a scene's woven material gives them (docs/scene-format.md);
/// `None` keeps the starting value. [`WovenOverrides::apply`] checks each given value and
/// writes it into a [`WovenParams`].
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct WovenOverrides {
    /// Warp radius `R_w` as a fraction of the warp spacing (0.5 = touching), `[0.01, 1]`.
    pub radius_warp: Option<f32>,
    /// Weft radius `R_f` as a fraction of the weft spacing, `[0.01, 1]`.
    pub radius_weft: Option<f32>,
    /// Mesh height `H0` above the yarn mid-plane as a fraction of the half-thickness, `[-1, 1]`.
    pub h0: Option<f32>,
    /// Parallax solver (docs/model.md §7.3).
    pub parallax: Option<ParallaxSolver>,
    /// Iterations of the parallax solver, `1..=64` (alone: the default solver with that many).
    pub parallax_iters: Option<u32>,
    /// Yarn-top model (docs/model.md §7.2).
    pub yarn_top: Option<YarnTop>,
    /// Inter-yarn shadowing (docs/model.md §8).
    pub shadowing: Option<bool>,
    /// Double-layer attenuation (docs/model.md §6).
    pub double_layer: Option<bool>,
    /// Ply and fibre detail (docs/model.md §4).
    pub fibre_detail: Option<bool>,
    /// The multiple-scattering lobe (docs/model.md §5.12).
    pub multiple_scattering: Option<bool>,
    /// Lobe combination (docs/model.md §5.8).
    pub combine: Option<CombineMode>,
    /// Shadow tolerance `ε_sh` as a fraction of the smaller radius, `[0, 1]` (docs/model.md §8).
    pub shadow_eps: Option<f32>,
    /// The warp family.
    pub warp: FamilyOverrides,
    /// The weft family.
    pub weft: FamilyOverrides,
}

/// One family's overrides (`warp = { ... }`, `weft = { ... }` in a scene): the four lobes'
/// parameters (docs/model.md §5) and the ply and fibre detail (docs/model.md §4).
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FamilyOverrides {
    /// The family's colour as a reflectance at normal view, each channel in `[0, 1]`
    /// ([`FamilyParams::colour`]: the body albedos are solved for when the material is built).
    /// Not together with `body_reflection` or `body_transmission`, which set the albedos
    /// directly (and end the fit of a starting colour).
    pub colour: Option<Vec3>,
    /// `η`, fibre refractive index, `[1, 3]`.
    pub eta: Option<f32>,
    /// `k_Sx`, specular reflection colour, `[0, 1]` per channel.
    pub spec_colour: Option<Vec3>,
    /// `(α_xu, α_xv)`, GGX roughness of the specular reflection, each `[MIN_ROUGHNESS, 1]`.
    pub spec_roughness: Option<Vec2>,
    /// `k_Sy`, specular transmission colour, `[0, 1]` per channel.
    pub trans_colour: Option<Vec3>,
    /// `α_y`, GGX roughness of the specular transmission, `[MIN_ROUGHNESS, 1]`.
    pub trans_roughness: Option<f32>,
    /// `ρ_x`, body reflection albedo, `[0, 1]` per channel.
    pub body_reflection: Option<Vec3>,
    /// `ρ_y`, body transmission albedo, `[0, 1]` per channel.
    pub body_transmission: Option<Vec3>,
    /// `m_r`, body reflection : transmission split, `[0, 1]`.
    pub m_r: Option<f32>,
    /// `β`, specular : body split, `[0, 1]`.
    pub beta: Option<f32>,
    /// `σ_S R`, specular forward extinction times the yarn radius, `[0, 1e4]`.
    pub sigma_spec_r: Option<f32>,
    /// `σ_B R`, body forward extinction times the yarn radius, `[0, 1e4]`.
    pub sigma_body_r: Option<f32>,
    /// `thr_p`, ply AO floor, `[0, 1]`.
    pub ao_floor_ply: Option<f32>,
    /// `thr_f`, fibre AO floor, `[0, 1]`.
    pub ao_floor_fibre: Option<f32>,
    /// Plies per yarn: a ring of that many touching plies, `1..=16`.
    pub plies: Option<u32>,
    /// Fibres per ply: a ring of that many touching fibres, `1..=255`.
    pub fibres: Option<u32>,
    /// `k_p R`, ply twist rate times the yarn radius, `[-20, 20]`.
    pub ply_twist_r: Option<f32>,
    /// `k_f R`, fibre twist rate times the yarn radius, `[-20, 20]`.
    pub fibre_twist_r: Option<f32>,
    /// How the cross-section AO is baked.
    pub ao_model: Option<AoModel>,
    /// Storage of the fibre textures.
    pub texture_precision: Option<TextureStorage>,
}

/// A parallax solver by name (`parallax` in a scene; docs/model.md §7.3): the
/// [`ParallaxMode`] without its iteration count, which `parallax_iters` gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ParallaxSolver {
    /// [`ParallaxMode::BracketedNewton`] (the default), 5 evaluations unless given.
    BracketedNewton,
    /// [`ParallaxMode::Bracketed`], 4 Illinois steps unless given.
    Bracketed,
    /// [`ParallaxMode::FixedPoint`], 4 iterations unless given.
    FixedPoint,
    /// [`ParallaxMode::PaperTwoStep`], reading B.
    PaperTwoStep,
    /// [`ParallaxMode::PaperTwoStep`], reading A.
    PaperTwoStepA,
    /// [`ParallaxMode::Off`].
    Off,
}

impl ParallaxSolver {
    /// The mode, with `iters` iterations where the solver has a count (`None`: its default).
    pub fn mode(self, iters: Option<u32>) -> ParallaxMode {
        match self {
            ParallaxSolver::BracketedNewton => ParallaxMode::BracketedNewton {
                iters: iters.unwrap_or(5),
                midpoint: true,
            },
            ParallaxSolver::Bracketed => ParallaxMode::Bracketed {
                iters: iters.unwrap_or(4),
                midpoint: true,
            },
            ParallaxSolver::FixedPoint => ParallaxMode::FixedPoint {
                n: iters.unwrap_or(4),
            },
            ParallaxSolver::PaperTwoStep => ParallaxMode::PaperTwoStep {
                reading: TwoStepReading::B,
            },
            ParallaxSolver::PaperTwoStepA => ParallaxMode::PaperTwoStep {
                reading: TwoStepReading::A,
            },
            ParallaxSolver::Off => ParallaxMode::Off,
        }
    }
}

/// Storage of the fibre textures by name (`texture_precision` in a scene).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum TextureStorage {
    /// [`TexturePrecision::default`]: 16-bit `δ`, 8-bit AO.
    Quantised,
    /// [`TexturePrecision::F32`].
    F32,
}

/// Collects the range errors of one [`WovenOverrides::apply`].
struct Checker {
    errors: Vec<ParamError>,
}

impl Checker {
    /// `v` when every component of it lies in `[min, max]` (never NaN), else `None` with the
    /// error recorded against the first offending component.
    fn range<const N: usize>(
        &mut self,
        family: Option<YarnFamily>,
        field: &'static str,
        v: [f32; N],
        min: f32,
        max: f32,
    ) -> Option<[f32; N]> {
        match v.iter().find(|x| !(**x >= min && **x <= max)) {
            None => Some(v),
            Some(&bad) => {
                self.errors.push(ParamError::OutOfRange {
                    family,
                    field,
                    value: bad as f64,
                    min: min as f64,
                    max: max as f64,
                });
                None
            }
        }
    }

    /// `target = v` when `v` is given and in range.
    fn scalar(
        &mut self,
        family: Option<YarnFamily>,
        field: &'static str,
        v: Option<f32>,
        (min, max): (f32, f32),
        target: &mut f32,
    ) {
        if let Some([x]) = v.and_then(|x| self.range(family, field, [x], min, max)) {
            *target = x;
        }
    }

    /// `target = v` when `v` is given and every channel is in `[0, 1]`.
    fn colour(
        &mut self,
        family: Option<YarnFamily>,
        field: &'static str,
        v: Option<Vec3>,
        target: &mut Vec3,
    ) {
        if let Some(c) = v.and_then(|c| self.range(family, field, c.to_array(), 0.0, 1.0)) {
            *target = Vec3::from_array(c);
        }
    }

    /// A count in `1..=max`, when given.
    fn count(
        &mut self,
        family: Option<YarnFamily>,
        field: &'static str,
        v: Option<u32>,
        max: u32,
    ) -> Option<u32> {
        let n = v?;
        if (1..=max).contains(&n) {
            Some(n)
        } else {
            self.errors.push(ParamError::OutOfRange {
                family,
                field,
                value: n as f64,
                min: 1.0,
                max: max as f64,
            });
            None
        }
    }
}

impl WovenOverrides {
    /// Write every given value into `params`. A value outside its range is left out and
    /// reported; every such value is reported (in field order), not only the first. The whole
    /// material is validated again when it is built ([`crate::WovenMaterial::new`]).
    pub fn apply(&self, params: &mut WovenParams) -> Result<(), Vec<ParamError>> {
        let mut c = Checker { errors: Vec::new() };
        let w = &mut params.weave;
        c.scalar(
            None,
            "radius_warp",
            self.radius_warp,
            (0.01, 1.0),
            &mut w.radius_warp,
        );
        c.scalar(
            None,
            "radius_weft",
            self.radius_weft,
            (0.01, 1.0),
            &mut w.radius_weft,
        );
        c.scalar(None, "h0", self.h0, (-1.0, 1.0), &mut w.h0);
        c.scalar(
            None,
            "shadow_eps",
            self.shadow_eps,
            (0.0, 1.0),
            &mut w.shadow_eps,
        );
        let iters = c.count(None, "parallax_iters", self.parallax_iters, 64);
        if self.parallax.is_some() || iters.is_some() {
            let solver = self.parallax.unwrap_or(ParallaxSolver::BracketedNewton);
            w.parallax = solver.mode(iters);
        }
        if let Some(top) = self.yarn_top {
            w.yarn_top = top;
        }
        for (field, value) in [
            (&mut params.shadowing, self.shadowing),
            (&mut params.double_layer, self.double_layer),
            (&mut params.fibre_detail, self.fibre_detail),
            (&mut params.multiple_scattering, self.multiple_scattering),
        ] {
            if let Some(v) = value {
                *field = v;
            }
        }
        if let Some(m) = self.combine {
            params.combine = m;
        }
        self.warp.apply(&mut c, YarnFamily::Warp, &mut params.warp);
        self.weft.apply(&mut c, YarnFamily::Weft, &mut params.weft);
        if c.errors.is_empty() {
            Ok(())
        } else {
            Err(c.errors)
        }
    }
}

impl FamilyOverrides {
    /// Write the given values into `f` (errors into `c`).
    fn apply(&self, c: &mut Checker, family: YarnFamily, f: &mut FamilyParams) {
        let fam = Some(family);
        let a = &mut f.appearance;
        if let Some(col) = self.colour {
            if self.body_reflection.is_some() || self.body_transmission.is_some() {
                c.errors.push(ParamError::Conflict {
                    family: fam,
                    field: "colour",
                    with: if self.body_reflection.is_some() {
                        "body_reflection"
                    } else {
                        "body_transmission"
                    },
                });
            } else if let Some(v) = c.range(fam, "colour", col.to_array(), 0.0, 1.0) {
                f.colour = Some(Vec3::from_array(v));
            }
        } else if self.body_reflection.is_some() || self.body_transmission.is_some() {
            // Raw albedos: the family is no longer fitted to a colour.
            f.colour = None;
        }
        c.scalar(fam, "eta", self.eta, (1.0, 3.0), &mut a.eta);
        c.colour(fam, "spec_colour", self.spec_colour, &mut a.spec_colour);
        if let Some(r) = self.spec_roughness
            && let Some(r) = c.range(fam, "spec_roughness", r.to_array(), MIN_ROUGHNESS, 1.0)
        {
            a.spec_roughness = Vec2::from_array(r);
        }
        c.colour(fam, "trans_colour", self.trans_colour, &mut a.trans_colour);
        c.scalar(
            fam,
            "trans_roughness",
            self.trans_roughness,
            (MIN_ROUGHNESS, 1.0),
            &mut a.trans_roughness,
        );
        c.colour(
            fam,
            "body_reflection",
            self.body_reflection,
            &mut a.body_reflection,
        );
        c.colour(
            fam,
            "body_transmission",
            self.body_transmission,
            &mut a.body_transmission,
        );
        c.scalar(fam, "m_r", self.m_r, (0.0, 1.0), &mut a.m_r);
        c.scalar(fam, "beta", self.beta, (0.0, 1.0), &mut a.beta);
        c.scalar(
            fam,
            "sigma_spec_r",
            self.sigma_spec_r,
            (0.0, 1e4),
            &mut a.sigma_spec_r,
        );
        c.scalar(
            fam,
            "sigma_body_r",
            self.sigma_body_r,
            (0.0, 1e4),
            &mut a.sigma_body_r,
        );
        c.scalar(
            fam,
            "ao_floor_ply",
            self.ao_floor_ply,
            (0.0, 1.0),
            &mut a.ao_floor_ply,
        );
        c.scalar(
            fam,
            "ao_floor_fibre",
            self.ao_floor_fibre,
            (0.0, 1.0),
            &mut a.ao_floor_fibre,
        );
        let fp = &mut f.fibre;
        c.scalar(
            fam,
            "ply_twist_r",
            self.ply_twist_r,
            (-20.0, 20.0),
            &mut fp.ply_twist_r,
        );
        c.scalar(
            fam,
            "fibre_twist_r",
            self.fibre_twist_r,
            (-20.0, 20.0),
            &mut fp.fibre_twist_r,
        );
        // A ring of touching circles, seeded as the defaults' rings are.
        let ring = |count, seed| Generator::Ring {
            count,
            radius: None,
            jitter: 0.0,
            seed,
        };
        if let Some(n) = c.count(fam, "plies", self.plies, 16) {
            fp.plies = ring(n, 1);
        }
        if let Some(n) = c.count(fam, "fibres", self.fibres, 255) {
            fp.fibres = ring(n, 2);
        }
        if let Some(ao) = self.ao_model {
            fp.ao = ao;
        }
        match self.texture_precision {
            Some(TextureStorage::Quantised) => fp.precision = TexturePrecision::default(),
            Some(TextureStorage::F32) => fp.precision = TexturePrecision::F32,
            None => {}
        }
    }
}
