//! The film: the beauty RGBA image plus AOV images.

mod aov;
mod filter;

pub use aov::Aov;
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

/// The rendered images.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB radiance and alpha (fraction of samples whose camera ray hit a non-null
    /// surface), row-major, top row first.
    pub beauty: Vec<[f32; 4]>,
    /// The requested AOVs, in the order they were requested.
    pub aovs: Vec<AovImage>,
    /// Samples accumulated per pixel (equal everywhere unless the render stopped mid-pass).
    pub samples: Vec<u32>,
}

impl Film {
    /// The AOV image of `aov`, if it was requested.
    pub fn aov(&self, aov: Aov) -> Option<&AovImage> {
        self.aovs.iter().find(|a| a.aov == aov)
    }
}
