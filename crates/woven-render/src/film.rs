//! The film: the beauty RGBA image plus AOV images.

mod aov;
mod exact_sum;
mod filter;

pub use aov::Aov;
pub use exact_sum::{ExactSum, LIMBS};
pub use filter::Filter;

/// One AOV image: `channels` interleaved `f32`s per pixel, row-major, top row first; the mean
/// over the pixel's samples.
#[derive(Clone, Debug, PartialEq)]
pub struct AovImage {
    /// Which AOV.
    pub aov: Aov,
    /// Channels per pixel.
    pub channels: usize,
    /// `width × height × channels` values.
    pub data: Vec<f32>,
}

/// The rendered images (of the whole image, or of a crop of it), and the exact sums they are
/// the means of.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels (of the crop).
    pub width: u32,
    /// Height in pixels (of the crop).
    pub height: u32,
    /// Column of the film's first pixel in the full image.
    pub x0: u32,
    /// Row of the film's first pixel in the full image.
    pub y0: u32,
    /// Linear RGB radiance and alpha (fraction of samples whose camera ray hit a non-null
    /// surface), row-major, top row first.
    pub beauty: Vec<[f32; 4]>,
    /// The requested AOVs, in the order they were requested.
    pub aovs: Vec<AovImage>,
    /// Samples accumulated per pixel (equal everywhere unless the render stopped mid-pass).
    pub samples: Vec<u32>,
    /// Per pixel the exact sums of [`Film::sum_channels`] channels: beauty R, G, B, then
    /// the AOV channels in order.
    pub sums: Vec<ExactSum>,
    /// Per pixel the number of samples whose camera ray hit a non-null surface (the alpha
    /// sum).
    pub hits: Vec<u32>,
}

/// The mean of `count` samples whose exact sum is `sum`: the sum rounded once to `f64`, times
/// `1 / count`, rounded to `f32` (0 without samples). Rendering and merging both resolve
/// pixels with it, so a merged image has the bits of the single render.
pub fn mean(sum: &ExactSum, count: u32) -> f32 {
    (sum.to_f64() * inverse(count)) as f32
}

/// The alpha of a pixel: `hits` of `count` samples.
pub fn alpha(hits: u32, count: u32) -> f32 {
    (hits as f64 * inverse(count)) as f32
}

fn inverse(count: u32) -> f64 {
    if count > 0 { 1.0 / count as f64 } else { 0.0 }
}

impl Film {
    /// Summed channels per pixel: 3 (beauty RGB) plus the AOV channels.
    pub fn sum_channels(&self) -> usize {
        3 + self.aovs.iter().map(|a| a.channels).sum::<usize>()
    }

    /// The AOV image of `aov`, if it was requested.
    pub fn aov(&self, aov: Aov) -> Option<&AovImage> {
        self.aovs.iter().find(|a| a.aov == aov)
    }
}
