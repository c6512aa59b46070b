//! Appearance parameters of one yarn family (docs/model.md §2, §5): the four lobes' colours,
//! roughnesses, splits and extinctions, and how the lobes combine.

use crate::error::{ParamError, check};
use crate::weave::hit::YarnFamily;
use glam::{Vec2, Vec3};

fn check3(
    family: Option<YarnFamily>,
    field: [&'static str; 3],
    v: Vec3,
    min: f32,
    max: f32,
) -> Result<(), ParamError> {
    check(family, field[0], v.x, min, max)?;
    check(family, field[1], v.y, min, max)?;
    check(family, field[2], v.z, min, max)
}

/// Smallest GGX roughness accepted (sharper lobes are outside what the tests cover).
pub const MIN_ROUGHNESS: f32 = 0.05;

/// How the four lobes are combined (docs/model.md §5.8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum CombineMode {
    /// Energy-safe: `β [f_x^S + c τ_S f_y^S] + (1 − β) S [m_r f_x^B + (1 − m_r) τ_B f_y^B]`,
    /// with the reciprocal factor `c(wo, wi) = min(1, q(wo), q(wi))` that keeps the specular pair's
    /// albedo ≤ 1 for any roughnesses, plus a reciprocal compensation lobe that returns the
    /// single-scattering GGX loss (docs/model.md §5.8). The default.
    #[default]
    Normalized,
    /// The KZP*24 code's form \[C\]: `m_r (f_x^S + S f_x^B) + (1 − m_r)(τ_S f_y^S + S τ_B f_y^B)`;
    /// not energy-safe (kept to match the code's parameter values).
    Additive,
}

/// Appearance of one yarn family: the four lobes' parameters (docs/model.md §2, §5, §6).
///
/// Colours are linear RGB reflectances in `[0, 1]`; roughnesses are GGX `α` in
/// `[MIN_ROUGHNESS, 1]`; extinctions are given times the yarn radius (dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct YarnAppearance {
    /// Fibre refractive index `η`, `[1, 3]`; default 1.5 \[C\].
    pub eta: f32,
    /// `k_Sx`, colour of the specular reflection `f_x^S`; default 1.0 [C, satin].
    pub spec_colour: Vec3,
    /// `(α_xu, α_xv)`: roughness of `f_x^S` across / along the fibre; default (0.2, 0.3) [C, satin].
    pub spec_roughness: Vec2,
    /// `k_Sy`, colour of the specular transmission `f_y^S`; default 0.1 \[C\].
    pub trans_colour: Vec3,
    /// `α_y`: isotropic roughness of `f_y^S`; default 0.9 \[C\].
    pub trans_roughness: f32,
    /// `ρ_x`, body-reflection albedo; default (0.045, 0.015, 0.0) \[C\].
    pub body_reflection: Vec3,
    /// `ρ_y`, body-transmission albedo; default `= ρ_x` \[C\].
    pub body_transmission: Vec3,
    /// `m_r`, body reflection : transmission split, `[0, 1]`; default 0.5 \[C\].
    pub m_r: f32,
    /// `β`, specular : body split (energy and sampling, paper §6.1), `[0, 1]`; default 0.5 \[PROP\].
    pub beta: f32,
    /// `σ_S R`: extinction of the specular forward lobe times the yarn radius, `[0, 1e4]`;
    /// default 11 [C-derived].
    pub sigma_spec_r: f32,
    /// `σ_B R`: extinction of the body forward lobe times the yarn radius, `[0, 1e4]`;
    /// default 0.6 [C-derived].
    pub sigma_body_r: f32,
    /// `thr_p`: ply AO floor, `[0, 1]`; default 0.6 [C, ellipse notebook].
    pub ao_floor_ply: f32,
    /// `thr_f`: fibre AO floor, `[0, 1]`; default 0.5 [C, ellipse notebook].
    pub ao_floor_fibre: f32,
}

impl Default for YarnAppearance {
    fn default() -> Self {
        let rho = Vec3::new(0.045, 0.015, 0.0);
        YarnAppearance {
            eta: 1.5,
            spec_colour: Vec3::ONE,
            spec_roughness: Vec2::new(0.2, 0.3),
            trans_colour: Vec3::splat(0.1),
            trans_roughness: 0.9,
            body_reflection: rho,
            body_transmission: rho,
            m_r: 0.5,
            beta: 0.5,
            sigma_spec_r: 11.0,
            sigma_body_r: 0.6,
            ao_floor_ply: 0.6,
            ao_floor_fibre: 0.5,
        }
    }
}

impl YarnAppearance {
    /// Check every field against its documented range.
    pub fn validate(&self, family: Option<YarnFamily>) -> Result<(), ParamError> {
        let f = family;
        check(f, "eta", self.eta, 1.0, 3.0)?;
        check3(
            f,
            ["spec_colour.r", "spec_colour.g", "spec_colour.b"],
            self.spec_colour,
            0.0,
            1.0,
        )?;
        check(
            f,
            "spec_roughness.x",
            self.spec_roughness.x,
            MIN_ROUGHNESS,
            1.0,
        )?;
        check(
            f,
            "spec_roughness.y",
            self.spec_roughness.y,
            MIN_ROUGHNESS,
            1.0,
        )?;
        check3(
            f,
            ["trans_colour.r", "trans_colour.g", "trans_colour.b"],
            self.trans_colour,
            0.0,
            1.0,
        )?;
        check(
            f,
            "trans_roughness",
            self.trans_roughness,
            MIN_ROUGHNESS,
            1.0,
        )?;
        check3(
            f,
            [
                "body_reflection.r",
                "body_reflection.g",
                "body_reflection.b",
            ],
            self.body_reflection,
            0.0,
            1.0,
        )?;
        check3(
            f,
            [
                "body_transmission.r",
                "body_transmission.g",
                "body_transmission.b",
            ],
            self.body_transmission,
            0.0,
            1.0,
        )?;
        check(f, "m_r", self.m_r, 0.0, 1.0)?;
        check(f, "beta", self.beta, 0.0, 1.0)?;
        check(f, "sigma_spec_r", self.sigma_spec_r, 0.0, 1e4)?;
        check(f, "sigma_body_r", self.sigma_body_r, 0.0, 1e4)?;
        check(f, "ao_floor_ply", self.ao_floor_ply, 0.0, 1.0)?;
        check(f, "ao_floor_fibre", self.ao_floor_fibre, 0.0, 1.0)
    }
}
