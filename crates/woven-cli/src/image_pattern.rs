//! A weave pattern from a picture (paper Fig. 15).
//!
//! A raw per-pixel threshold gives arbitrary floats and yarns that never interlace, i.e. a cloth
//! that falls apart. Instead the grey value of each cell is quantised into `K` classes (dark to
//! light), and each class is filled with its own weave, aligned to the global cell grid: by default
//! `sateen8, twill1/3, twill3/1, satin8` — from weft-faced (the weft colour shows) to warp-faced
//! (the warp colour shows). Floats are then capped where two classes meet
//! (docs/model.md §11.3; paper Figs. 14–15).
//!
//! Orientation: pattern row `i` = warp `i` (runs along U, V-band `i`), column `j` = weft `j`.
//! Image column `x` becomes weft `x`. With `upright` (the default) image row 0 (the top) becomes
//! the **last** warp (largest V), so the picture appears upright on a mesh whose V axis points up
//! (the OBJ convention); without it image row 0 becomes warp 0. Grey is the Rec. 709 weighting of
//! the stored (sRGB-encoded) values, so the classes follow perceived lightness.

use std::path::Path;

use woven_core::{MAX_SIDE, PatternError, WeavePattern};

use crate::weaves;

/// Largest accepted picture side in pixels (the image is decoded whole).
pub const MAX_IMAGE_SIDE: usize = 8192;

/// The default class weaves, dark to light.
pub const DEFAULT_FILL: [&str; 4] = ["sateen8", "twill1/3", "twill3/1", "satin8"];

/// Default float cap (cells), docs/model.md §11.3.
pub const DEFAULT_MAX_FLOAT: usize = 8;

/// How a picture becomes a pattern.
#[derive(Clone, Debug)]
pub struct ImagePatternOptions {
    /// Weaves for the grey classes, darkest first (at least 2).
    pub fill: Vec<WeavePattern>,
    /// Longest allowed float in cells (at least 2).
    pub max_float: usize,
    /// Pattern size `(rows, cols)`; `None` = one cell per pixel. The picture is sampled at the
    /// nearest pixel.
    pub size: Option<(usize, usize)>,
    /// Image row 0 becomes the last warp (true) or warp 0 (false).
    pub upright: bool,
}

impl ImagePatternOptions {
    /// The defaults: [`DEFAULT_FILL`], [`DEFAULT_MAX_FLOAT`], one cell per pixel, upright.
    pub fn new() -> Self {
        Self {
            fill: DEFAULT_FILL
                .iter()
                .map(|n| weaves::named(n).expect("default fill weaves are legal"))
                .collect(),
            max_float: DEFAULT_MAX_FLOAT,
            size: None,
            upright: true,
        }
    }
}

impl Default for ImagePatternOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// A grey picture in memory: `width x height` values in `[0, 1]`, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct GreyImage {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Grey values, `width * height`.
    pub pixels: Vec<f32>,
}

/// What the conversion did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImagePatternStats {
    /// Cells in each class (darkest first; only the first `fill.len()` entries are used).
    pub class_cells: [usize; 16],
    /// Cells flipped to cap floats.
    pub flipped: usize,
}

/// Why a picture could not become a pattern.
#[derive(Debug)]
#[non_exhaustive]
pub enum ImagePatternError {
    /// The file could not be read or decoded.
    Read(String),
    /// The picture is larger than [`MAX_IMAGE_SIDE`] per side.
    TooLarge {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
    },
    /// Fewer than 2 or more than 16 fill weaves.
    BadClassCount(usize),
    /// The pattern could not be built (size, float cap).
    Pattern(PatternError),
}

impl std::fmt::Display for ImagePatternError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Read(e) => write!(f, "{e}"),
            Self::TooLarge { width, height } => write!(
                f,
                "the picture is {width}x{height} pixels; at most {MAX_IMAGE_SIDE} per side are accepted"
            ),
            Self::BadClassCount(n) => write!(f, "{n} fill weaves given; 2 to 16 are needed"),
            Self::Pattern(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ImagePatternError {}

impl GreyImage {
    /// Read a picture (PNG, or Radiance HDR clamped to `[0, 1]`) as grey, refusing oversized
    /// files before decoding them.
    pub fn read(path: &Path) -> Result<Self, ImagePatternError> {
        let reader = image::ImageReader::open(path)
            .and_then(|r| r.with_guessed_format())
            .map_err(|e| ImagePatternError::Read(format!("cannot open {}: {e}", path.display())))?;
        let (w, h) = reader
            .into_dimensions()
            .map_err(|e| ImagePatternError::Read(format!("cannot read {}: {e}", path.display())))?;
        let (width, height) = (w as usize, h as usize);
        if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
            return Err(ImagePatternError::TooLarge { width, height });
        }
        let img = image::ImageReader::open(path)
            .and_then(|r| r.with_guessed_format())
            .map_err(|e| ImagePatternError::Read(format!("cannot open {}: {e}", path.display())))?
            .decode()
            .map_err(|e| {
                ImagePatternError::Read(format!("cannot decode {}: {e}", path.display()))
            })?;
        let rgb = img.to_rgb32f();
        let pixels = rgb
            .pixels()
            .map(|p| (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]).clamp(0.0, 1.0))
            .collect();
        Ok(Self {
            width,
            height,
            pixels,
        })
    }
}

/// Convert a grey picture into a weavable pattern.
pub fn pattern_from_image(
    img: &GreyImage,
    opts: &ImagePatternOptions,
) -> Result<(WeavePattern, ImagePatternStats), ImagePatternError> {
    let k = opts.fill.len();
    if !(2..=16).contains(&k) {
        return Err(ImagePatternError::BadClassCount(k));
    }
    if img.width == 0 || img.height == 0 || img.pixels.len() != img.width * img.height {
        return Err(ImagePatternError::Pattern(PatternError::Empty));
    }
    let (rows, cols) = opts.size.unwrap_or((img.height, img.width));
    if rows > MAX_SIDE || cols > MAX_SIDE || rows == 0 || cols == 0 {
        return Err(ImagePatternError::Pattern(if rows == 0 || cols == 0 {
            PatternError::Empty
        } else {
            PatternError::TooLarge {
                width: cols,
                height: rows,
                max: MAX_SIDE,
            }
        }));
    }
    let class_of = |i: usize, j: usize| {
        let r = if opts.upright { rows - 1 - i } else { i };
        let y = (r * img.height / rows).min(img.height - 1);
        let x = (j * img.width / cols).min(img.width - 1);
        let g = img.pixels[y * img.width + x];
        ((g * k as f32) as usize).min(k - 1)
    };
    let mut stats = ImagePatternStats {
        class_cells: [0; 16],
        flipped: 0,
    };
    for i in 0..rows {
        for j in 0..cols {
            stats.class_cells[class_of(i, j)] += 1;
        }
    }
    let mut p = WeavePattern::from_fn(cols, rows, |i, j| {
        opts.fill[class_of(i, j)].get(i as i64, j as i64)
    })
    .map_err(ImagePatternError::Pattern)?;
    stats.flipped = p
        .cap_floats(opts.max_float)
        .map_err(ImagePatternError::Pattern)?;
    Ok((p, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> GreyImage {
        GreyImage {
            width: w,
            height: h,
            pixels: (0..w * h)
                .map(|k| (k % w) as f32 / (w - 1) as f32)
                .collect(),
        }
    }

    #[test]
    fn grey_classes_become_weaves_and_floats_stay_capped() {
        // A horizontal ramp: dark (weft-faced) on the left, light (warp-faced) on the right.
        let img = ramp(64, 48);
        let (p, stats) = pattern_from_image(&img, &ImagePatternOptions::new()).unwrap();
        assert_eq!((p.height(), p.width()), (48, 64));
        assert_eq!(stats.class_cells[..4].iter().sum::<usize>(), 48 * 64);
        let w = p.weavability();
        assert!(w.is_weavable(), "{w:?}");
        assert!(
            w.longest_float_row <= DEFAULT_MAX_FLOAT && w.longest_float_col <= DEFAULT_MAX_FLOAT
        );
        let warp_frac = |j0: usize, j1: usize| {
            let mut n = 0;
            for i in 0..48 {
                for j in j0..j1 {
                    n += usize::from(p.get(i as i64, j as i64));
                }
            }
            n as f64 / (48 * (j1 - j0)) as f64
        };
        // Class fills: sateen8 1/8 warp, twill1/3 1/4, twill3/1 3/4, satin8 7/8 (up to capping).
        let fr: Vec<f64> = (0..4).map(|c| warp_frac(c * 16 + 2, c * 16 + 14)).collect();
        for (got, want) in fr.iter().zip([0.125, 0.25, 0.75, 0.875]) {
            assert!((got - want).abs() < 0.05, "{fr:?}");
        }
    }

    #[test]
    fn upright_puts_image_row_zero_on_the_last_warp() {
        // Top half black, bottom half white.
        let img = GreyImage {
            width: 16,
            height: 16,
            pixels: (0..256).map(|k| if k < 128 { 0.0 } else { 1.0 }).collect(),
        };
        let frac = |p: &WeavePattern, rows: std::ops::Range<i64>| {
            let n = rows.clone().count() * 16;
            rows.flat_map(|i| (0..16).map(move |j| (i, j)))
                .filter(|&(i, j)| p.get(i, j))
                .count() as f64
                / n as f64
        };
        let mut o = ImagePatternOptions::new();
        let (up, _) = pattern_from_image(&img, &o).unwrap();
        assert!(frac(&up, 0..6) > 0.8 && frac(&up, 10..16) < 0.2);
        o.upright = false;
        let (down, _) = pattern_from_image(&img, &o).unwrap();
        assert!(frac(&down, 0..6) < 0.2 && frac(&down, 10..16) > 0.8);
    }

    #[test]
    fn resampling_and_bad_options() {
        let img = ramp(10, 10);
        let mut o = ImagePatternOptions::new();
        o.size = Some((40, 30));
        let (p, _) = pattern_from_image(&img, &o).unwrap();
        assert_eq!((p.height(), p.width()), (40, 30));
        o.size = Some((MAX_SIDE + 1, 4));
        assert!(matches!(
            pattern_from_image(&img, &o),
            Err(ImagePatternError::Pattern(PatternError::TooLarge { .. }))
        ));
        o.size = None;
        o.fill.truncate(1);
        assert!(matches!(
            pattern_from_image(&img, &o),
            Err(ImagePatternError::BadClassCount(1))
        ));
        let mut o = ImagePatternOptions::new();
        o.max_float = 1;
        assert!(matches!(
            pattern_from_image(&img, &o),
            Err(ImagePatternError::Pattern(PatternError::BadFloatCap {
                max: 1
            }))
        ));
    }
}
