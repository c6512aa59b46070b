//! The render-time 1D cross-section textures (docs/model.md §4.3, §4.4; paper §4.2): copies of a
//! [`BakedTexture`] behind [`TexelFetch`], quantised ([`Texture1D`]) and `f32` ([`TextureF32`]).

#[cfg(test)]
use super::xsection::Texel;
use super::xsection::{BakedTexture, Circle, bad, wrap_pi};
use crate::error::ParamError;
use crate::math::PI;
#[cfg(test)]
use crate::math::{TAU, rem_euclid};
use alloc::vec::Vec;

/// What one render-time texture fetch returns (docs/model.md §4.4): interpolated `δ` and AO, and the
/// nearer texel's circle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fetched {
    /// Normal perturbation `δ` (radians).
    pub delta: f32,
    /// AO in `[0, 1]`.
    pub ao: f32,
    /// Index of the circle of the nearer texel.
    pub index: u8,
}

/// A render-time texture: one fetch per lookup at an angle in *turns* in `[0, 1]` (docs/model.md
/// §4.4: `u = t · N_tex`, `j = ⌊u⌋`, linear `δ` and AO between `j` and `j + 1 mod N_tex`, circle
/// of the nearer texel). Implemented by [`Texture1D`] (quantised) and [`TextureF32`].
pub(crate) trait TexelFetch {
    /// Fetch at `t ∈ [0, 1]` turns (values outside are clamped to the end texels).
    fn fetch(&self, t: f32) -> Fetched;
    #[cfg(test)]
    /// The circles the indices refer to.
    fn circles(&self) -> &[Circle];
}

#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
struct QTexel {
    delta: i16,
    index: u8,
    ao: u8,
}

/// Quantised render-time texture (docs/model.md §4.3 storage): `δ` as a signed integer of
/// `delta_bits` bits (step `π / (2^(bits−1) − 1)`; 16 bits by default), circle index `u8`, AO
/// in `ao_bits` bits (8 by default): 4 bytes per texel, one extra texel (a copy of the first) so
/// that a fetch never wraps, plus the circle table.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Texture1D {
    texels: Vec<QTexel>,
    n: usize,
    n_f: f32,
    delta_step: f32,
    delta_half: i32,
    ao_step: f32,
    circles: Vec<Circle>,
}

impl Texture1D {
    #[cfg(test)]
    /// Quantise a bake at the default precision (16-bit `δ`, 8-bit AO); fails like
    /// [`Texture1D::quantised`].
    pub(crate) fn from_baked(b: &BakedTexture) -> Result<Texture1D, ParamError> {
        Texture1D::quantised(b, 16, 8)
    }

    /// Quantise a bake with `delta_bits ∈ 2..=16` bits for `δ` and `ao_bits ∈ 1..=8` for AO;
    /// fails on bits out of range and on a bake whose channels disagree in length or whose
    /// circle indices are out of range.
    pub(crate) fn quantised(
        b: &BakedTexture,
        delta_bits: u8,
        ao_bits: u8,
    ) -> Result<Texture1D, ParamError> {
        if !(2..=16).contains(&delta_bits) {
            return Err(bad("delta_bits", delta_bits as f32, 2.0, 16.0));
        }
        if !(1..=8).contains(&ao_bits) {
            return Err(bad("ao_bits", ao_bits as f32, 1.0, 8.0));
        }
        let n = check_baked(b)?;
        let half = (1i32 << (delta_bits - 1)) - 1;
        let delta_step = PI / half as f32;
        let amax = ((1u32 << ao_bits) - 1) as f32;
        let mut texels: Vec<QTexel> = (0..n)
            .map(|j| QTexel {
                delta: crate::math::round(b.delta[j] / delta_step)
                    .clamp(-(half as f32), half as f32) as i16,
                index: b.index[j],
                ao: crate::math::round(b.ao[j].clamp(0.0, 1.0) * amax) as u8,
            })
            .collect();
        texels.push(texels[0]);
        Ok(Texture1D {
            texels,
            n,
            n_f: n as f32,
            delta_step,
            delta_half: half,
            ao_step: 1.0 / amax,
            circles: b.circles.clone(),
        })
    }

    #[cfg(test)]
    /// Interpolated lookup at angle `theta` (radians, any real; wrapped), docs/model.md §4.4.
    #[inline]
    pub(crate) fn lookup(&self, theta: f32) -> Texel {
        texel_of(self, rem_euclid(theta, TAU) * (1.0 / TAU))
    }

    /// Heap bytes held (texels plus the circle table).
    pub(crate) fn storage_bytes(&self) -> usize {
        self.texels.len() * core::mem::size_of::<QTexel>()
            + self.circles.len() * core::mem::size_of::<Circle>()
    }
}

/// A bake's texel count, after checking that its channels agree and its indices are valid.
fn check_baked(b: &BakedTexture) -> Result<usize, ParamError> {
    let n = b.delta.len();
    if !(1..=65536).contains(&n) || b.index.len() != n || b.ao.len() != n {
        return Err(bad("texels", n as f32, 1.0, 65536.0));
    }
    let nc = b.circles.len();
    if let Some(&i) = b.index.iter().find(|&&i| i as usize >= nc) {
        return Err(bad("texel circle index", i as f32, 0.0, nc as f32 - 1.0));
    }
    Ok(n)
}

#[cfg(test)]
fn texel_of<T: TexelFetch>(tex: &T, t: f32) -> Texel {
    let f = tex.fetch(t);
    let c = &tex.circles()[f.index as usize];
    Texel {
        delta: f.delta,
        phase: c.phase,
        rad: c.centre.length(),
        radius: c.radius,
        ao: f.ao,
        index: f.index,
    }
}

/// `(⌊u⌋ clamped to [0, n−1], u − ⌊u⌋ clamped to [0, 1])` for `u = t · n`.
#[inline(always)]
fn texel_coord(t: f32, n: usize, n_f: f32) -> (usize, f32) {
    let u = t * n_f;
    // `as i32` (one truncating conversion) rather than `as usize`; `u ≥ 0` for `t ≥ 0`.
    let j = (u as i32).clamp(0, n as i32 - 1) as usize;
    (j, (u - j as f32).clamp(0.0, 1.0))
}

impl TexelFetch for Texture1D {
    #[inline(always)]
    fn fetch(&self, t: f32) -> Fetched {
        let (j, w) = texel_coord(t, self.n, self.n_f);
        let (a, b) = (self.texels[j], self.texels[j + 1]);
        let mut dd = b.delta as i32 - a.delta as i32;
        let full = 2 * self.delta_half;
        dd -= if dd > self.delta_half { full } else { 0 };
        dd += if dd < -self.delta_half { full } else { 0 };
        Fetched {
            delta: (a.delta as f32 + w * dd as f32) * self.delta_step,
            // `b − a` in integers, then one conversion: the same `f32` as `b as f32 − a as f32`
            // (both exact for 8-bit values).
            ao: (a.ao as f32 + w * (b.ao as i32 - a.ao as i32) as f32) * self.ao_step,
            index: if w < 0.5 { a.index } else { b.index },
        }
    }
    #[cfg(test)]
    #[inline(always)]
    fn circles(&self) -> &[Circle] {
        &self.circles
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct FTexel {
    delta: f32,
    ddelta: f32,
    ao: f32,
    dao: f32,
    index: u8,
    index_next: u8,
}

/// Full-precision render-time texture (the reference for the quantised one): per texel `δ`,
/// the wrapped difference to the next texel, AO and its difference, and both circle indices
/// (20 bytes per texel), so that a fetch reads one texel.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TextureF32 {
    texels: Vec<FTexel>,
    n_f: f32,
    circles: Vec<Circle>,
}

impl TextureF32 {
    /// Build from a bake (no quantisation); fails on a bake whose channels disagree in length
    /// or whose circle indices are out of range.
    pub(crate) fn from_baked(b: &BakedTexture) -> Result<TextureF32, ParamError> {
        let n = check_baked(b)?;
        let texels = (0..n)
            .map(|j| {
                let k = if j + 1 == n { 0 } else { j + 1 };
                FTexel {
                    delta: b.delta[j],
                    ddelta: wrap_pi(b.delta[k] - b.delta[j]),
                    ao: b.ao[j],
                    dao: b.ao[k] - b.ao[j],
                    index: b.index[j],
                    index_next: b.index[k],
                }
            })
            .collect();
        Ok(TextureF32 {
            texels,
            n_f: n as f32,
            circles: b.circles.clone(),
        })
    }

    /// Heap bytes held (texels plus the circle table).
    pub(crate) fn storage_bytes(&self) -> usize {
        self.texels.len() * core::mem::size_of::<FTexel>()
            + self.circles.len() * core::mem::size_of::<Circle>()
    }
}

impl TexelFetch for TextureF32 {
    #[inline(always)]
    fn fetch(&self, t: f32) -> Fetched {
        let (j, w) = texel_coord(t, self.texels.len(), self.n_f);
        let a = self.texels[j];
        Fetched {
            delta: a.delta + w * a.ddelta,
            ao: a.ao + w * a.dao,
            index: if w < 0.5 { a.index } else { a.index_next },
        }
    }
    #[cfg(test)]
    #[inline(always)]
    fn circles(&self) -> &[Circle] {
        &self.circles
    }
}
