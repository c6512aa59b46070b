//! Ply and fibre frames from the two 1D textures with twist (paper §4.2; model.md §4.4, §4.5).
//!
//! Yarn level: `θ_Y = ψ − k_p l − φ_yarn(id)` indexes the yarn texture (ply circles) → ply
//! tangent (helix of the hit ply) and ply normal; ply level: `θ_F = ω_p − k_f l_p − φ_ply` indexes
//! the ply texture (fibre circles) → fibre tangent and normal. `φ_yarn = 2π·hash(family, global
//! id)` (SplitMix64, model.md §12 item 22) breaks repetition across tiles; `φ_ply` adds a hash of
//! the ply index [PROP]. Twist phases are reduced modulo `2π` in `f64` (model.md §1, §3.6).

use super::xsection::{BakedTexture, CrossSection, Generator, Texture1D, hash_unit};
use crate::bysdf::params::{ParamError, check};
use crate::frame::Frame;
use crate::math::{TAU, atan2, cos, rem_euclid_f64, sin};
use crate::weave::hit::{YarnFamily, YarnHit};

/// Parameters of the ply and fibre detail of one yarn family (model.md §2, §4).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FibreParams {
    /// Yarn cross-section (ply circles); default 3 plies of radius 0.45 R on a touching ring [C].
    pub plies: Generator,
    /// Ply cross-section (fibre circles); default a ring of 40 touching fibres inscribed in the ply
    /// (the code's count and touching ring [C], rescaled to fit the ply boundary [PROP]).
    pub fibres: Generator,
    /// `k_p R`: ply twist rate times the yarn radius (radians per yarn radius of length;
    /// `> 0` = S twist), `[-20, 20]`; default 2/3 [C].
    pub ply_twist_r: f32,
    /// `k_f R`: fibre twist rate about the ply axis times the yarn radius, `[-20, 20]`; default
    /// −0.6 [C, ellipse notebook; the sweater script's −3 is also in range].
    pub fibre_twist_r: f32,
    /// Texels per texture, `16..=65536`; default 1000 [C].
    pub resolution: u32,
    /// AO segments per texel (code AO), `0..=100000`; default 1000 [C].
    pub ao_rays: u32,
    /// Seed of the AO jitter.
    pub seed: u64,
}

impl Default for FibreParams {
    fn default() -> Self {
        FibreParams {
            plies: Generator::Ring {
                count: 3,
                radius: Some(0.45),
                jitter: 0.0,
                seed: 1,
            },
            fibres: Generator::Ring {
                count: 40,
                radius: None,
                jitter: 0.0,
                seed: 2,
            },
            ply_twist_r: 2.0 / 3.0,
            fibre_twist_r: -0.6,
            resolution: 1000,
            ao_rays: 1000,
            seed: 3,
        }
    }
}

/// The fibre frame and AO factors at a yarn point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetailFrame {
    /// `t` = `s_s` across the fibre, `b` = `t_s` along it, `n` = `n_s` the fibre normal; local
    /// shading frame of the mesh.
    pub frame: Frame,
    /// Raw ply AO `ao_p ∈ [0, 1]`.
    pub ao_ply: f32,
    /// Raw fibre AO `ao_f ∈ [0, 1]`.
    pub ao_fibre: f32,
    /// Index of the ply hit.
    pub ply: u8,
}

/// Both baked textures of one family plus the twist rates.
#[derive(Clone, Debug, PartialEq)]
pub struct FibreDetail {
    yarn_tex: Texture1D,
    ply_tex: Texture1D,
    k_p_r: f64,
    k_f_r: f64,
    ply_ring: f32,
    /// Full-precision bakes (for tests and diagnostics; not used when shading).
    pub baked: (BakedTexture, BakedTexture),
}

/// The smooth yarn frame when detail is off: `n` = cylinder normal, `b` along the yarn.
#[inline]
pub fn yarn_frame(hit: &YarnHit) -> Frame {
    let n = hit.normal;
    let along = (hit.tangent - n * n.dot(hit.tangent)).normalize_or(hit.tangent);
    Frame {
        t: along.cross(n),
        b: along,
        n,
    }
}

/// `φ_yarn = 2π·hash(family, id)` in `[0, 2π)`.
#[inline]
pub fn yarn_offset(family: YarnFamily, id: i64) -> f64 {
    let f = match family {
        YarnFamily::Warp => 0x57A9_u64,
        YarnFamily::Weft => 0x3EF7_u64,
    };
    core::f64::consts::TAU * hash_unit(f, id as u64)
}

impl FibreDetail {
    /// Generate both cross-sections and bake them.
    pub fn new(p: &FibreParams) -> Result<FibreDetail, ParamError> {
        check(None, "ply_twist_r", p.ply_twist_r, -20.0, 20.0)?;
        check(None, "fibre_twist_r", p.fibre_twist_r, -20.0, 20.0)?;
        let yarn = CrossSection::generate(&p.plies)?;
        let ply = CrossSection::generate(&p.fibres)?;
        let yb = yarn.bake(p.resolution as usize, p.ao_rays as usize, p.seed)?;
        let pb = ply.bake(p.resolution as usize, p.ao_rays as usize, p.seed ^ 0xABCD)?;
        Ok(FibreDetail {
            yarn_tex: Texture1D::from_baked(&yb),
            ply_tex: Texture1D::from_baked(&pb),
            k_p_r: p.ply_twist_r as f64,
            k_f_r: p.fibre_twist_r as f64,
            ply_ring: yarn.mean_centre_distance(),
            baked: (yb, pb),
        })
    }

    /// Render-time storage of both quantised textures (bytes).
    pub fn storage_bytes(&self) -> usize {
        self.yarn_tex.storage_bytes() + self.ply_tex.storage_bytes()
    }

    /// The fibre frame at a yarn point (model.md §4.4), with the quantised textures.
    #[inline]
    pub fn lookup(&self, hit: &YarnHit) -> DetailFrame {
        self.lookup_impl(hit, |t| self.yarn_tex.lookup(t), |t| self.ply_tex.lookup(t))
    }

    /// The same with the full-precision bakes (quantisation tests).
    pub fn lookup_f32(&self, hit: &YarnHit) -> DetailFrame {
        self.lookup_impl(hit, |t| self.baked.0.lookup(t), |t| self.baked.1.lookup(t))
    }

    #[inline]
    fn lookup_impl(
        &self,
        hit: &YarnHit,
        ytex: impl Fn(f32) -> super::xsection::Texel,
        ptex: impl Fn(f32) -> super::xsection::Texel,
    ) -> DetailFrame {
        let r = (hit.radius as f64).max(1e-30);
        let (x, y, t) = (hit.lateral, hit.ref_normal, hit.tangent);
        let n = hit.normal;
        // Yarn level.
        let kpl = self.k_p_r / r * hit.l;
        let phi_y = yarn_offset(hit.family, hit.yarn_id);
        let theta_y = rem_euclid_f64(hit.psi as f64 - kpl - phi_y, core::f64::consts::TAU) as f32;
        let ty = ytex(theta_y);
        let gamma = rem_euclid_f64(ty.phase as f64 + kpl, core::f64::consts::TAU) as f32;
        let rk = ty.rad * self.k_p_r as f32;
        let tp = (x * (rk * cos(gamma)) + y * (-rk * sin(gamma)) + t).normalize_or(t);
        let (sd, cd) = (sin(ty.delta), cos(ty.delta));
        let n1 = n * cd + n.cross(t) * sd;
        let np = (n1 - tp * n1.dot(tp)).normalize_or(n);
        let yp = (y - tp * y.dot(tp)).normalize_or(y);
        let xp = yp.cross(tp);
        let omega = atan2(np.dot(xp), np.dot(yp)) as f64;
        let rp0k = self.ply_ring as f64 * self.k_p_r;
        let lp = hit.l * crate::math::f64::sqrt(1.0 + rp0k * rp0k);
        // Ply level.
        let kfl = self.k_f_r / r * lp;
        let phi_p = TAU as f64 * hash_unit(hit.yarn_id as u64 ^ 0x9137, ty.index as u64);
        let theta_f = rem_euclid_f64(omega - kfl - phi_p, core::f64::consts::TAU) as f32;
        let tf_ = ptex(theta_f);
        let gamma_f = rem_euclid_f64(tf_.phase as f64 + kfl, core::f64::consts::TAU) as f32;
        let rfk = tf_.rad * ty.radius * self.k_f_r as f32;
        let tf = (xp * (rfk * cos(gamma_f)) + yp * (-rfk * sin(gamma_f)) + tp).normalize_or(tp);
        let nh = (np - tf * np.dot(tf)).normalize_or(np);
        let (sf, cf) = (sin(tf_.delta), cos(tf_.delta));
        let nf = (nh * cf + nh.cross(tf) * sf).normalize_or(nh);
        let ts = (tf - nf * tf.dot(nf)).normalize_or(tf);
        DetailFrame {
            frame: Frame {
                t: ts.cross(nf),
                b: ts,
                n: nf,
            },
            ao_ply: ty.ao,
            ao_fibre: tf_.ao,
            ply: ty.index,
        }
    }
}
