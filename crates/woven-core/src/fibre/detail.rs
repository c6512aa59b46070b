//! Ply and fibre frames from the two 1D textures with twist (paper §4.2; docs/model.md §4.4, §4.5).
//!
//! Yarn level: `θ_Y = ψ − k_p l − φ_yarn(id)` indexes the yarn texture (ply circles) → ply
//! tangent (helix of the hit ply) and ply normal; ply level: `θ_F = ω_p − k_f l_p − φ_ply` indexes
//! the ply texture (fibre circles) → fibre tangent and normal. `φ_yarn = 2π·hash(family, global
//! id)` (SplitMix64, docs/model.md §12 item 22) breaks repetition across tiles; `φ_ply` adds a hash of
//! the ply index \[PROP\]. Twist phases are reduced modulo one turn in `f64` (docs/model.md §1, §3.6).
//!
//! ## How the lookup is evaluated
//!
//! [`FibreDetail::lookup_reference`] transcribes §4.4 literally. [`FibreDetail::lookup`] computes
//! the same quantities with the algebra done at build time (about half the work;
//! its distance to the reference is bounded in `fibre/tests/lookup.rs`):
//! * phases are kept in *turns*; `f64` only for `k_p l`, `k_f l_p` and the hashes, reduced by
//!   truncation; one `sin_cos_turns` of each twist phase, combined with each circle's stored
//!   `|c| (cos φ, sin φ)` by the angle-sum identities (no trig per circle);
//! * in the yarn basis `(L, N_ref, T)` the ply tangent is `(a, b, 1)/D` with `(a, b) = r k
//!   (cos γ, −sin γ)` and `D = sqrt(1 + (r k)²)` a per-circle constant; the ply frame then has the
//!   closed forms `X_p = (1, 0, −a)/E`, `Y_p = (−ab, 1 + a², −b)/(E D)`, `E = sqrt(1 + a²)`, and
//!   `ω_p = atan2(D (n'_x − a n'_z), −ab n'_x + (1 + a²) n'_y − b n'_z)` (the common factor
//!   `1/(E D)` cancels);
//! * the fibre level is solved in the ply basis the same way and mapped to the mesh frame once;
//!   the fibre normal is a rotation of a unit vector about the unit fibre tangent, so neither it
//!   nor the final tangent needs renormalising;
//! * `atan2` and `sin/cos` are the branch-free polynomials of [`crate::math`] in turns; the two
//!   length phases share one lane-parallel `sin_cos_turns2`, the vector algebra runs in `Vec3A`
//!   lanes (both bit-identical to the scalar forms);
//! * the cylinder normal rotated by `δ_Y` is `(sin, cos)(ψ + δ_Y)` in the yarn basis (ψ is the
//!   normal's angle, docs/model.md §1), one `sin_cos_turns` instead of projecting `hit.normal`
//!   (differs from the projection by float rounding only; `fibre/tests/lookup.rs` checks the
//!   identity on mapped hits).

#[cfg(test)]
use super::hash::hash_unit;
use super::hash::mix64;
use super::texture::{TexelFetch, Texture1D, TextureF32};
use super::xsection::{AoModel, BakedTexture, CrossSection, Generator};
use crate::error::{ParamError, check};
use crate::frame::Frame;
use crate::math::{TAU, atan2_turns_finite, rem_turn_f64, sin_cos_turns2};
#[cfg(test)]
use crate::math::{atan2, cos, rem_euclid_f64, sin};
use crate::weave::hit::{YarnFamily, YarnHit};
use alloc::vec::Vec;
use glam::Vec3A;

/// Precision of the render-time textures (docs/model.md §4.3 storage).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[non_exhaustive]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum TexturePrecision {
    /// `δ` in `delta_bits` bits (`2..=16`, step `π / (2^(bits−1) − 1)`) and AO in `ao_bits` bits
    /// (`1..=8`); 4 bytes per texel. Default: 16 and 8.
    Quantised {
        /// Bits of the normal perturbation `δ`.
        delta_bits: u8,
        /// Bits of the AO.
        ao_bits: u8,
    },
    /// `f32` channels (20 bytes per texel): the reference for the quantisation checks.
    F32,
}

impl Default for TexturePrecision {
    fn default() -> Self {
        TexturePrecision::Quantised {
            delta_bits: 16,
            ao_bits: 8,
        }
    }
}

/// Parameters of the ply and fibre detail of one yarn family (docs/model.md §2, §4).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FibreParams {
    /// Yarn cross-section (ply circles); default 3 plies of radius 0.45 R on a touching ring \[C\].
    pub plies: Generator,
    /// Ply cross-section (fibre circles); default a ring of 40 touching fibres inscribed in the ply
    /// (the code's count and touching ring \[C\], rescaled to fit the ply boundary \[PROP\]).
    pub fibres: Generator,
    /// `k_p R`: ply twist rate times the yarn radius (radians per yarn radius of length;
    /// `> 0` = S twist), `[-20, 20]`; default 2/3 \[C\].
    pub ply_twist_r: f32,
    /// `k_f R`: fibre twist rate about the ply axis times the yarn radius, `[-20, 20]`; default
    /// −0.6 [C, ellipse notebook; the sweater script's −3 is also in range].
    pub fibre_twist_r: f32,
    /// Texels per texture, `16..=65536`; default 1000 \[C\].
    pub resolution: u32,
    /// AO segments per texel (code AO), `0..=100000`; default 1000 \[C\].
    pub ao_rays: u32,
    /// Seed of the AO jitter.
    pub seed: u64,
    /// How the AO is baked (docs/model.md §4.3); default [`AoModel::Geometric`], the exact
    /// cosine-weighted open fraction of each texel's outward half-plane (no rays, no
    /// rescale). [`AoModel::Code`] is the KZP*24 code's min–max rescaled AO; measured on a
    /// white plain weave the geometric AO
    /// raises the mean AO factor from 0.77 to 0.85 (default floors) and the directional albedo
    /// from 0.857 to 0.897 at normal view (`fibre/tests/geometric_ao.rs`). The floors
    /// `ao_floor_ply`/`ao_floor_fibre` apply to either.
    pub ao: AoModel,
    /// Precision of the textures the fibre lookup reads; default 16-bit `δ`, 8-bit AO.
    pub precision: TexturePrecision,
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
            ao: AoModel::Geometric,
            precision: TexturePrecision::default(),
        }
    }
}

/// The fibre frame and AO factors at a yarn point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DetailFrame {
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

impl DetailFrame {
    /// The AO factor `S_p S_f` with the floors `thr_p`, `thr_f` (docs/model.md §4.4):
    /// `S_p = ao_p (1 − thr_p) + thr_p`, `S_f = ao_f (1 − thr_f) + thr_f`. What the surface model
    /// and the explicit tubes multiply their body lobes by.
    #[inline(always)]
    pub(crate) fn ao_factor(&self, thr_p: f32, thr_f: f32) -> f32 {
        let sp = self.ao_ply * (1.0 - thr_p) + thr_p;
        let sf = self.ao_fibre * (1.0 - thr_f) + thr_f;
        sp * sf
    }
}

/// Per ply circle (yarn texture): the twist terms of the ply tangent, precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PlyEntry {
    /// `k_p R · |c| cos φ`, `k_p R · |c| sin φ`.
    kc: f32,
    ks: f32,
    /// `D = sqrt(1 + (k_p R |c|)²)`.
    d: f32,
    inv_d: f32,
    /// `k_f R · ρ_ply` (fibre helix rate times the ply radius, per unit `|c_f|`).
    kf: f32,
}

/// Per fibre circle (ply texture): `|c| cos φ`, `|c| sin φ`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FibreEntry {
    rc: f32,
    rs: f32,
}

/// Both baked textures of one family plus the twist rates.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FibreDetail {
    yarn_q: Texture1D,
    ply_q: Texture1D,
    yarn_f: TextureF32,
    ply_f: TextureF32,
    plies: Vec<PlyEntry>,
    fibres: Vec<FibreEntry>,
    /// `k_p R / 2π`: turns of ply twist per yarn radius of length.
    kp_turns: f64,
    /// `k_f R sqrt(1 + (r_p0 k_p R)²) / 2π`: turns of fibre twist per yarn radius of yarn length.
    kf_turns: f64,
    use_f32: bool,
    k_p_r: f64,
    k_f_r: f64,
    ply_ring: f32,
    /// Full-precision bakes (for tests and diagnostics; not used when shading).
    pub baked: (BakedTexture, BakedTexture),
}

/// The smooth yarn frame when detail is off: `n` = cylinder normal, `b` along the yarn.
#[inline]
pub(crate) fn yarn_frame(hit: &YarnHit) -> Frame {
    let n = hit.normal;
    let along = (hit.tangent - n * n.dot(hit.tangent)).normalize_or(hit.tangent);
    Frame {
        t: along.cross(n),
        b: along,
        n,
    }
}

const HASH_KEY: u64 = 0x6A09_E667_F3BC_C909;
const WARP_KEY: u64 = mix64(0x57A9 ^ HASH_KEY);
const WEFT_KEY: u64 = mix64(0x3EF7 ^ HASH_KEY);

#[inline(always)]
fn unit_f64(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

#[cfg(test)]
/// `φ_yarn = 2π·hash(family, id)` in `[0, 2π)`.
#[inline]
pub(crate) fn yarn_offset(family: YarnFamily, id: i64) -> f64 {
    core::f64::consts::TAU * yarn_offset_turns(family, id)
}

/// `φ_yarn / 2π` (= `hash_unit(family key, id)`, one finaliser per call: the family's half of
/// the hash is a constant).
#[inline(always)]
fn yarn_offset_turns(family: YarnFamily, id: i64) -> f64 {
    let key = match family {
        YarnFamily::Warp => WARP_KEY,
        YarnFamily::Weft => WEFT_KEY,
    };
    unit_f64(mix64(key.wrapping_add(id as u64)))
}

/// `φ_ply / 2π = hash_unit(id ^ 0x9137, ply)`.
#[inline(always)]
fn ply_offset_turns(id: i64, ply: u8) -> f64 {
    unit_f64(mix64(
        mix64((id as u64 ^ 0x9137) ^ HASH_KEY).wrapping_add(ply as u64),
    ))
}

/// `x − ⌊x⌋` for a value known to lie in `[−1, 1]` (the texture fetch clamps an exact 1).
#[inline(always)]
fn wrap_turn(x: f32) -> f32 {
    x + if x < 0.0 { 1.0 } else { 0.0 }
}

impl FibreDetail {
    /// Generate both cross-sections and bake them.
    pub(crate) fn new(p: &FibreParams) -> Result<FibreDetail, ParamError> {
        check(None, "ply_twist_r", p.ply_twist_r, -20.0, 20.0)?;
        check(None, "fibre_twist_r", p.fibre_twist_r, -20.0, 20.0)?;
        let yarn = CrossSection::generate(&p.plies)?;
        let ply = CrossSection::generate(&p.fibres)?;
        let (res, rays) = (p.resolution as usize, p.ao_rays as usize);
        let yb = yarn.bake_with(res, p.ao, rays, p.seed)?;
        let pb = ply.bake_with(res, p.ao, rays, p.seed ^ 0xABCD)?;
        let (db, ab) = match p.precision {
            TexturePrecision::Quantised {
                delta_bits,
                ao_bits,
            } => (delta_bits, ao_bits),
            TexturePrecision::F32 => (16, 8),
        };
        let (kp, kf) = (p.ply_twist_r, p.fibre_twist_r);
        let plies = yarn
            .circles()
            .iter()
            .map(|c| {
                let kr = kp * c.centre.length();
                let d = crate::math::sqrt(1.0 + kr * kr);
                PlyEntry {
                    // |c| (cos φ, sin φ) = (centre.y, centre.x) in the ψ convention.
                    kc: kp * c.centre.y,
                    ks: kp * c.centre.x,
                    d,
                    inv_d: 1.0 / d,
                    kf: kf * c.radius,
                }
            })
            .collect();
        let fibres = ply
            .circles()
            .iter()
            .map(|c| FibreEntry {
                rc: c.centre.y,
                rs: c.centre.x,
            })
            .collect();
        let ply_ring = yarn.mean_centre_distance();
        let rp0k = ply_ring as f64 * kp as f64;
        Ok(FibreDetail {
            yarn_q: Texture1D::quantised(&yb, db, ab)?,
            ply_q: Texture1D::quantised(&pb, db, ab)?,
            yarn_f: TextureF32::from_baked(&yb)?,
            ply_f: TextureF32::from_baked(&pb)?,
            plies,
            fibres,
            kp_turns: kp as f64 / core::f64::consts::TAU,
            kf_turns: kf as f64 * crate::math::f64::sqrt(1.0 + rp0k * rp0k)
                / core::f64::consts::TAU,
            use_f32: p.precision == TexturePrecision::F32,
            k_p_r: kp as f64,
            k_f_r: kf as f64,
            ply_ring,
            baked: (yb, pb),
        })
    }

    /// Render-time storage of both textures [`FibreDetail::lookup`] reads (bytes).
    pub(crate) fn storage_bytes(&self) -> usize {
        if self.use_f32 {
            self.yarn_f.storage_bytes() + self.ply_f.storage_bytes()
        } else {
            self.yarn_q.storage_bytes() + self.ply_q.storage_bytes()
        }
    }

    /// The fibre frame at a yarn point (docs/model.md §4.4), with the textures of the chosen
    /// [`FibreParams::precision`] (quantised by default).
    #[inline]
    pub(crate) fn lookup(&self, hit: &YarnHit) -> DetailFrame {
        if self.use_f32 {
            self.lookup_with(&self.yarn_f, &self.ply_f, hit)
        } else {
            self.lookup_with(&self.yarn_q, &self.ply_q, hit)
        }
    }

    #[cfg(test)]
    /// [`FibreDetail::lookup`] with the quantised textures whatever the precision setting.
    #[inline]
    pub(crate) fn lookup_quantised(&self, hit: &YarnHit) -> DetailFrame {
        self.lookup_with(&self.yarn_q, &self.ply_q, hit)
    }

    #[cfg(test)]
    /// [`FibreDetail::lookup`] with the full-precision textures (quantisation tests).
    #[inline]
    pub(crate) fn lookup_f32(&self, hit: &YarnHit) -> DetailFrame {
        self.lookup_with(&self.yarn_f, &self.ply_f, hit)
    }

    /// The fast evaluation of docs/model.md §4.4 (see the module docs) with the given textures.
    #[inline]
    fn lookup_with<T: TexelFetch>(&self, ytex: &T, ptex: &T, hit: &YarnHit) -> DetailFrame {
        const INV_TAU: f32 = 1.0 / TAU;
        // The vector algebra runs in SSE lanes (`Vec3A`): the same IEEE operations in the same
        // order per component as the scalar form, so the results are bit-identical to it.
        let (lat, nref, tan) = (
            Vec3A::from(hit.lateral),
            Vec3A::from(hit.ref_normal),
            Vec3A::from(hit.tangent),
        );
        // `if` rather than `f64::max`: the same value for every input, NaN included, without
        // the NaN fix-up sequence.
        let r = hit.radius as f64;
        let lr = hit.l / if r > 1e-30 { r } else { 1e-30 };
        // Yarn level: θ_Y = ψ − k_p l − φ_yarn, in turns.
        let kpl = self.kp_turns * lr;
        let hy = yarn_offset_turns(hit.family, hit.yarn_id);
        let psi_t = hit.psi * INV_TAU;
        let ty = wrap_turn(rem_turn_f64(psi_t as f64 - kpl - hy) as f32);
        let fy = ytex.fetch(ty);
        let pe = self.plies[fy.index as usize];
        // Ply tangent (a, b, 1)/D: (a, b) = r k (cos γ, −sin γ), γ = φ_p + k_p l.
        let kfl = self.kf_turns * lr;
        let ((s1, c1), (s2, c2)) =
            sin_cos_turns2(rem_turn_f64(kpl) as f32, rem_turn_f64(kfl) as f32);
        let a = pe.kc * c1 - pe.ks * s1;
        let b = -(pe.ks * c1 + pe.kc * s1);
        // Cylinder normal rotated by δ_Y about T, in the yarn basis: the normal is
        // `(sin ψ, cos ψ, 0)` there (ψ is its angle in the cross-section, docs/model.md §1), so the
        // rotated one is `(sin, cos)(ψ + δ_Y)`, one `sin_cos_turns` of the summed angle.
        let (n1x, n1y) = sin_cos_turns2(psi_t + fy.delta * INV_TAU, 0.0).0;
        // ω_p (common factor 1/(E D) dropped) and the ply normal in the ply basis, unnormalised.
        let one_a2 = 1.0 + a * a;
        let qx = pe.d * n1x;
        let qy = -a * b * n1x + one_a2 * n1y;
        let omega = atan2_turns_finite(qx, qy);
        // Ply level: θ_F = ω_p − k_f l_p − φ_ply.
        let g = rem_turn_f64(kfl + ply_offset_turns(hit.yarn_id, fy.index)) as f32;
        let fp = ptex.fetch(wrap_turn(omega - g));
        let fe = self.fibres[fp.index as usize];
        let c = pe.kf * (fe.rc * c2 - fe.rs * s2);
        let dv = -pe.kf * (fe.rs * c2 + fe.rc * s2);
        let f2 = 1.0 + c * c + dv * dv;
        let inv_f = 1.0 / crate::math::sqrt(f2);
        // N̂ ∝ q − T_f (q·T_f), T_f = (c, dv, 1)/F, in the ply basis.
        let m = qx * c + qy * dv;
        let nh = Vec3A::new(qx * f2 - c * m, qy * f2 - dv * m, -m);
        let nn = nh.length_squared();
        let nh = nh * (1.0 / crate::math::sqrt(if nn > 1e-30 { nn } else { 1e-30 }));
        let tf = Vec3A::new(c, dv, 1.0) * inv_f;
        let (sf, cf) = sin_cos_turns2(fp.delta * INV_TAU, 0.0).0;
        let nf = nh * cf + nh.cross(tf) * sf;
        // Ply basis → yarn basis → mesh frame.
        let inv_e = 1.0 / crate::math::sqrt(one_a2);
        let inv_ed = inv_e * pe.inv_d;
        let xp = Vec3A::new(inv_e, 0.0, -a * inv_e);
        let yp = Vec3A::new(-a * b * inv_ed, one_a2 * inv_ed, -b * inv_ed);
        let tp = Vec3A::new(a * pe.inv_d, b * pe.inv_d, pe.inv_d);
        let to_mesh = |v: Vec3A| {
            let y = xp * v.x + yp * v.y + tp * v.z;
            lat * y.x + nref * y.y + tan * y.z
        };
        let (ts, ns) = (to_mesh(tf), to_mesh(nf));
        DetailFrame {
            frame: Frame {
                t: ts.cross(ns).into(),
                b: ts.into(),
                n: ns.into(),
            },
            ao_ply: fy.ao,
            ao_fibre: fp.ao,
            ply: fy.index,
        }
    }

    #[cfg(test)]
    /// A literal transcription of docs/model.md §4.4 on the full-precision bakes (`f64` phases,
    /// libm trigonometry, every vector renormalised): the reference the fast
    /// [`FibreDetail::lookup`] is tested against.
    pub(crate) fn lookup_reference(&self, hit: &YarnHit) -> DetailFrame {
        let r = (hit.radius as f64).max(1e-30);
        let (x, y, t) = (hit.lateral, hit.ref_normal, hit.tangent);
        let n = hit.normal;
        // Yarn level.
        let kpl = self.k_p_r / r * hit.l;
        let phi_y = TAU as f64
            * hash_unit(
                match hit.family {
                    YarnFamily::Warp => 0x57A9,
                    YarnFamily::Weft => 0x3EF7,
                },
                hit.yarn_id as u64,
            );
        let theta_y = rem_euclid_f64(hit.psi as f64 - kpl - phi_y, core::f64::consts::TAU) as f32;
        let ty = self.baked.0.lookup(theta_y);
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
        let tf_ = self.baked.1.lookup(theta_f);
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
