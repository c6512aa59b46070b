//! The per-family, per-material part of the BYSDF: the four lobes, the splits and the energy
//! tables, built once from a [`YarnAppearance`] (docs/model.md §5).

use super::energy::{C2_N, EnergyTable, MU_N};
use super::ggx::Ggx;
use super::lobe::{BodyReflection, BodyTransmission, SpecularReflection, SpecularTransmission};
use super::multiple_scattering::{ForwardTable, LayerAlbedo, MultipleScattering};
use super::params::{CombineMode, YarnAppearance};
use crate::error::ParamError;
use glam::{Vec2, Vec3};

/// Luminance weights (docs/model.md §1).
#[inline(always)]
pub(crate) fn lum(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// The per-family, per-material part of the BYSDF: lobes, splits and energy tables, built once
/// from a [`YarnAppearance`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FamilyLobes {
    /// `f_x^S`.
    pub spec_x: SpecularReflection,
    /// `f_y^S` (surface version).
    pub spec_y: SpecularTransmission,
    /// `f_x^B`.
    pub body_x: BodyReflection,
    /// `f_y^B`.
    pub body_y: BodyTransmission,
    /// `β`.
    pub beta: f32,
    /// `m_r`.
    pub m_r: f32,
    /// Combination mode.
    pub mode: CombineMode,
    pub(crate) table: EnergyTable,
    /// `q` per energy-table cell (see [`FamilyLobes::energy_q`]).
    pub(crate) q_cells: [f32; MU_N * C2_N],
    pub(crate) lum_kx: f32,
    pub(crate) lum_ky: f32,
    pub(crate) lum_rx: f32,
    pub(crate) lum_ry: f32,
    /// `f_x^B`'s [`BodyReflection::parts`] and `f_y^B`'s value `ρ_y/π`, per material (refreshed
    /// by [`FamilyLobes::tinted`]).
    pub(crate) bx_parts: (Vec3, Vec3),
    pub(crate) by_f: Vec3,
    /// The multiple-scattering lobe's data (docs/model.md §5.12), `None` when it is off.
    pub(crate) ms: Option<MultipleScattering>,
}

impl FamilyLobes {
    /// Build the lobes from validated parameters.
    pub(crate) fn new(p: &YarnAppearance, mode: CombineMode) -> Result<FamilyLobes, ParamError> {
        p.validate(None)?;
        let gx = Ggx {
            alpha: p.spec_roughness,
        };
        let gy = Ggx {
            alpha: Vec2::splat(p.trans_roughness),
        };
        let body_x = BodyReflection::from_albedo(p.body_reflection, p.eta);
        let table = EnergyTable::build(gx, gy, p.eta);
        let (kx_max, ky_max) = (p.spec_colour.max_element(), p.trans_colour.max_element());
        let mut q_cells = [0.0f32; MU_N * C2_N];
        for (cell, q) in q_cells.iter_mut().enumerate() {
            *q = Self::q_of_bounds(kx_max, ky_max, table.cell_bounds(cell));
        }
        Ok(FamilyLobes {
            spec_x: SpecularReflection {
                k: p.spec_colour,
                ggx: gx,
                eta: p.eta,
            },
            spec_y: SpecularTransmission {
                k: p.trans_colour,
                ggx: gy,
                eta: p.eta,
            },
            body_x,
            body_y: BodyTransmission {
                rho: p.body_transmission,
            },
            beta: p.beta,
            m_r: p.m_r,
            mode,
            table,
            q_cells,
            lum_kx: lum(p.spec_colour),
            lum_ky: lum(p.trans_colour),
            lum_rx: lum(body_x.albedo()),
            lum_ry: lum(p.body_transmission),
            bx_parts: body_x.parts(),
            by_f: p.body_transmission * crate::math::INV_PI,
            ms: None,
        })
    }

    /// The forward specular pair's lower-bound table of this family (docs/model.md §5.12).
    pub(crate) fn forward_table(&self) -> ForwardTable {
        ForwardTable::build(
            self.spec_y.ggx,
            self.spec_y.eta,
            &self.table,
            |w| self.energy_q(w),
            self.mode,
        )
    }

    /// This family's layer albedos (docs/model.md §5.12) with its forward table `forward`.
    pub(crate) fn layer(&self, forward: &ForwardTable) -> LayerAlbedo {
        LayerAlbedo::of(self, forward.mean())
    }

    /// A copy with the multiple-scattering lobe on: this family's `forward` table, and `other`
    /// the crossing family's layer albedos.
    pub(crate) fn with_multiple_scattering(
        &self,
        forward: ForwardTable,
        other: LayerAlbedo,
    ) -> FamilyLobes {
        let mut l = self.clone();
        l.ms = Some(MultipleScattering {
            own: self.layer(&forward),
            forward,
            other,
        });
        l
    }

    /// These lobes with `old`'s multiple-scattering lobe, if it had one (its forward table, which
    /// depends on the specular lobes only, and the crossing family's layer albedos), its own
    /// layer albedos refreshed from these lobes' colours. For lobes rebuilt with other body
    /// albedos.
    pub(crate) fn keeping_multiple_scattering(mut self, old: &FamilyLobes) -> FamilyLobes {
        self.ms = old.ms.clone();
        self.refresh_layer();
        self
    }

    /// Refresh the multiple-scattering lobe's own layer albedos after a change of colours.
    fn refresh_layer(&mut self) {
        let Some(mean) = self.ms.as_ref().map(|m| m.forward.mean()) else {
            return;
        };
        let own = LayerAlbedo::of(self, mean);
        if let Some(ms) = &mut self.ms {
            ms.own = own;
        }
    }

    /// A copy with other body albedos: `ρ_x` of `f_x^B` and `ρ_y` of `f_y^B` (each channel in
    /// `[0, 1]`), every cached term refreshed; the same lobes as [`FamilyLobes::new`] with
    /// those albedos, bit for bit (the colour solve evaluates its trials with it).
    pub(crate) fn with_body_albedo(&self, rho_x: Vec3, rho_y: Vec3) -> FamilyLobes {
        let mut l = self.clone();
        l.body_x = BodyReflection::from_albedo(rho_x, self.spec_x.eta);
        l.body_y = BodyTransmission { rho: rho_y };
        l.lum_rx = lum(l.body_x.albedo());
        l.lum_ry = lum(rho_y);
        l.bx_parts = l.body_x.parts();
        l.by_f = rho_y * crate::math::INV_PI;
        l.refresh_layer();
        l
    }

    /// A copy with the body lobes scaled by the tint `t` (each channel in `[0, 1]`): `α'` and
    /// `R_d` of `f_x^B` and `ρ_y` of `f_y^B` (per-yarn tints, `woven`); selection weights and
    /// the specular lobes unchanged.
    pub(crate) fn tinted(&self, t: Vec3) -> FamilyLobes {
        let mut l = self.clone();
        l.body_x.alpha_prime *= t;
        l.body_x.rd *= t;
        l.body_y.rho *= t;
        l.bx_parts = l.body_x.parts();
        l.by_f = l.body_y.rho * crate::math::INV_PI;
        l.refresh_layer();
        l
    }

    /// `q(w)` of the energy-normalised mode (module docs), in `[0, 1]`: piecewise constant on
    /// the energy table's cells, so read from [`FamilyLobes::q_cells`] (built once by
    /// [`Self::q_of_bounds`], the same operations bit for bit).
    #[inline]
    pub(crate) fn energy_q(&self, w: Vec3) -> f32 {
        self.q_cells[EnergyTable::cell(w)]
    }

    /// `q` from the bounds `(Ê_x, Ê_y)` of a cell.
    fn q_of_bounds(kx_max: f32, ky_max: f32, (ex, ey): (f32, f32)) -> f32 {
        let den = ky_max * ey;
        if den <= 0.0 {
            return 1.0;
        }
        ((1.0 - kx_max * ex) / den).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-material caches read by the per-sample code equal what they replace, bit for
    /// bit: `q(w)` per energy-table cell against `q` from [`EnergyTable::bounds`], and the body
    /// parts after [`FamilyLobes::tinted`] against the tinted lobes' own.
    #[test]
    fn cached_terms_equal_the_direct_formulas() {
        let p = YarnAppearance {
            spec_colour: Vec3::new(0.9, 0.7, 0.5),
            trans_colour: Vec3::new(0.3, 0.6, 0.8),
            ..YarnAppearance::default()
        };
        let l = FamilyLobes::new(&p, CombineMode::Normalized).unwrap();
        let (kx, ky) = (p.spec_colour.max_element(), p.trans_colour.max_element());
        for i in 0..200 {
            for j in 0..64 {
                let z = (i as f32 + 0.5) / 200.0;
                let phi = core::f32::consts::TAU * (j as f32 + 0.25) / 64.0;
                let r = crate::math::safe_sqrt(1.0 - z * z);
                let (s, c) = crate::math::sin_cos_turns(phi / core::f32::consts::TAU);
                for w in [Vec3::new(r * c, r * s, z), Vec3::new(r * c, r * s, -z)] {
                    let want = FamilyLobes::q_of_bounds(kx, ky, l.table.bounds(w));
                    assert_eq!(l.energy_q(w).to_bits(), want.to_bits(), "{w:?}");
                }
            }
        }
        let t = l.tinted(Vec3::new(0.25, 0.5, 1.0));
        let (m, s) = t.body_x.parts();
        assert_eq!(t.bx_parts.0.to_array(), m.to_array());
        assert_eq!(t.bx_parts.1.to_array(), s.to_array());
        assert_eq!(
            t.by_f.to_array(),
            (t.body_y.rho * crate::math::INV_PI).to_array()
        );
        let (wo, wi) = (Vec3::new(0.3, 0.1, 0.9), Vec3::new(-0.2, 0.5, 0.4));
        assert_eq!(
            BodyReflection::f_up_parts(m, s, wo.z, wi.z).to_array(),
            t.body_x.f_up(wo, wi).to_array()
        );
    }
}
