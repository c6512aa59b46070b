//! Image files: the EXR output (beauty RGBA + AOV channels + metadata), the tone-mapped PNG
//! preview, atomic writes, and reading environment maps (Radiance `.hdr`, OpenEXR).

use std::fs;
use std::path::Path;

use anyhow::{Context, Result, bail};
use exr::prelude::*;

use crate::outputs::{Format, write_atomically};

/// Largest accepted environment map side (pixels); bigger files are refused before decoding.
pub const MAX_ENV_SIDE: usize = 16384;

/// One named plane set of the output: `name.channel` for each channel, values interleaved.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Layer name (`albedo`, `N`, ...); empty for the beauty layer (channels `R`, `G`, `B`, `A`).
    pub name: String,
    /// Channel names (`R`, `G`, `B` / `X`, `Y`, `Z` / `Z` alone for depth).
    pub channels: Vec<String>,
    /// `width * height * channels.len()` values, row-major from the top-left pixel, interleaved.
    pub data: Vec<f32>,
}

impl Layer {
    /// A layer from interleaved data.
    pub fn new(name: &str, channels: &[&str], data: Vec<f32>) -> Self {
        Self {
            name: name.to_string(),
            channels: channels.iter().map(|c| c.to_string()).collect(),
            data,
        }
    }

    /// The full EXR channel name of channel `c` (`albedo.R`, or `R` for the beauty layer).
    pub fn channel_name(&self, c: usize) -> String {
        if self.name.is_empty() {
            self.channels[c].clone()
        } else {
            format!("{}.{}", self.name, self.channels[c])
        }
    }
}

/// Everything written to the EXR: layers plus text metadata.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct OutputImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The beauty layer first (`name` empty, channels `R G B A`), then the AOVs.
    pub layers: Vec<Layer>,
    /// Extra header attributes (`woven.samples`, `woven.seconds`, ...), written as text.
    pub metadata: Vec<(String, String)>,
    /// Where the image lies in the full frame, `[x0, y0, full width, full height]` (the EXR
    /// data and display windows); `None`: it is the full frame.
    pub window: Option<[usize; 4]>,
    /// Unsigned-integer channels `(name, width * height values)`: a part's exact sums.
    pub u32_channels: Vec<(String, Vec<u32>)>,
}

impl OutputImage {
    /// The beauty layer's RGB of pixel `(x, y)` (zeros when there is no beauty layer).
    pub fn beauty_rgb(&self, x: usize, y: usize) -> [f32; 3] {
        match self.layers.iter().find(|l| l.name.is_empty()) {
            Some(l) => {
                let n = l.channels.len();
                let k = (y * self.width + x) * n;
                [
                    l.data[k],
                    l.data[k + 1.min(n - 1)],
                    l.data[k + 2.min(n - 1)],
                ]
            }
            None => [0.0; 3],
        }
    }
}

/// The EXR header attribute that holds all of [`OutputImage::metadata`], one `key = value`
/// line per entry, sorted by key, so that the file's bytes do not depend on map order.
pub const METADATA_ATTRIBUTE: &str = "woven";

/// Write the EXR atomically (see [`crate::outputs`]).
pub fn write_exr(path: &Path, img: &OutputImage) -> Result<()> {
    write_atomically(path, Format::Exr, |tmp| write_exr_to(tmp, img.clone()))
}

/// Write the EXR to `file` directly: one part, ZIP-compressed 32-bit float channels, AOVs as
/// `layer.channel`, the metadata in one text attribute ([`METADATA_ATTRIBUTE`]). Takes the
/// image so that each layer's memory goes to its planes rather than being copied.
pub fn write_exr_to(file: &Path, img: OutputImage) -> Result<()> {
    let path = file;
    let (w, h) = (img.width, img.height);
    let mut channels = Vec::new();
    for layer in img.layers {
        let n = layer.channels.len();
        if layer.data.len() != w * h * n {
            bail!(
                "internal error: layer `{}` has {} values for {}x{}x{}",
                layer.name,
                layer.data.len(),
                w,
                h,
                n
            );
        }
        for c in 0..n {
            let plane: Vec<f32> = layer.data.iter().skip(c).step_by(n).copied().collect();
            channels.push(AnyChannel::new(
                layer.channel_name(c).as_str(),
                FlatSamples::F32(plane),
            ));
        }
    }
    for (name, plane) in &img.u32_channels {
        if plane.len() != w * h {
            bail!(
                "internal error: channel `{name}` has {} values",
                plane.len()
            );
        }
        channels.push(AnyChannel::new(
            name.as_str(),
            FlatSamples::U32(plane.clone()),
        ));
    }
    let channels = AnyChannels::sort(SmallVec::from_vec(channels));
    let mut attributes = LayerAttributes::named("beauty");
    let [x0, y0, fw, fh] = img.window.unwrap_or([0, 0, w, h]);
    attributes.layer_position = Vec2(x0 as i32, y0 as i32);
    if !img.metadata.is_empty() {
        let mut lines: Vec<String> = img
            .metadata
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        lines.sort();
        attributes.other.insert(
            Text::from(METADATA_ATTRIBUTE),
            AttributeValue::Text(Text::from(lines.join("\n").as_str())),
        );
    }
    let layer = exr::image::Layer::new((w, h), attributes, Encoding::SMALL_LOSSLESS, channels);
    let display = IntegerBounds::new(Vec2(0, 0), Vec2(fw, fh));
    Image::new(ImageAttributes::new(display), layer)
        .write()
        .to_file(file)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The tone curve of the PNG preview.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToneCurve {
    /// Clamp to `[0, 1]`, then the sRGB transfer function.
    Srgb,
    /// A filmic shoulder (the Narkowicz fit of the ACES reference curve), then sRGB.
    #[default]
    Filmic,
}

/// The sRGB transfer function (linear → encoded), `[0, 1]` → `[0, 1]`.
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Map one linear value through exposure (stops) and the curve to an 8-bit sRGB value.
/// Non-finite and negative values map to 0.
pub fn tone_map(c: f32, exposure: f32, curve: ToneCurve) -> u8 {
    let x = if c.is_finite() {
        (c * exposure.exp2()).max(0.0)
    } else {
        0.0
    };
    let y = match curve {
        ToneCurve::Srgb => x,
        ToneCurve::Filmic => (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14),
    };
    (linear_to_srgb(y.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

/// Write the PNG preview of the beauty layer atomically.
pub fn write_png(path: &Path, img: &OutputImage, exposure: f32, curve: ToneCurve) -> Result<()> {
    write_atomically(path, Format::Png, |tmp| {
        write_png_to(tmp, img, exposure, curve)
    })
}

/// Write the PNG preview of the beauty layer to `file` directly.
pub fn write_png_to(file: &Path, img: &OutputImage, exposure: f32, curve: ToneCurve) -> Result<()> {
    let mut rgb = Vec::with_capacity(img.width * img.height * 3);
    for y in 0..img.height {
        for x in 0..img.width {
            for c in img.beauty_rgb(x, y) {
                rgb.push(tone_map(c, exposure, curve));
            }
        }
    }
    write_png8_to(
        file,
        img.width,
        img.height,
        &rgb,
        image::ExtendedColorType::Rgb8,
    )
}

/// Write an 8-bit RGB PNG atomically.
pub fn write_png_rgb8(path: &Path, width: usize, height: usize, rgb: &[u8]) -> Result<()> {
    write_png8(path, width, height, rgb, image::ExtendedColorType::Rgb8)
}

/// Write 8-bit pixels of `colour` as a PNG, atomically.
fn write_png8(
    path: &Path,
    width: usize,
    height: usize,
    data: &[u8],
    colour: image::ExtendedColorType,
) -> Result<()> {
    write_atomically(path, Format::Png, |tmp| {
        write_png8_to(tmp, width, height, data, colour)
    })
}

/// Write 8-bit pixels of `colour` as a PNG to `file` directly.
pub fn write_png8_to(
    file: &Path,
    width: usize,
    height: usize,
    data: &[u8],
    colour: image::ExtendedColorType,
) -> Result<()> {
    image::save_buffer_with_format(
        file,
        data,
        width as u32,
        height as u32,
        colour,
        image::ImageFormat::Png,
    )
    .with_context(|| format!("cannot write {}", file.display()))
}

/// A linear RGB picture read from disk (environment maps).
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major from the top-left pixel.
    pub pixels: Vec<[f32; 3]>,
}

/// Read a Radiance `.hdr` or OpenEXR file as linear RGB, refusing files over
/// [`MAX_ENV_SIDE`] per side before decoding.
pub fn read_rgb(path: &Path) -> Result<RgbImage> {
    if !path.is_file() {
        bail!("file not found: {}", path.display());
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let too_big = |w: usize, h: usize| {
        (w > MAX_ENV_SIDE || h > MAX_ENV_SIDE).then(|| {
            anyhow::anyhow!(
                "{} is {w}x{h} pixels; at most {MAX_ENV_SIDE} per side are accepted",
                path.display()
            )
        })
    };
    if ext == "exr" {
        let meta = exr::meta::MetaData::read_from_file(path, false)
            .with_context(|| format!("cannot read the EXR header of {}", path.display()))?;
        let header = meta
            .headers
            .first()
            .with_context(|| format!("{} has no image", path.display()))?;
        let size = header.layer_size;
        if let Some(e) = too_big(size.width(), size.height()) {
            return Err(e);
        }
        let img = exr::prelude::read_first_rgba_layer_from_file(
            path,
            |res, _| RgbImage {
                width: res.width(),
                height: res.height(),
                pixels: vec![[0.0; 3]; res.width() * res.height()],
            },
            |img: &mut RgbImage, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                let k = pos.y() * img.width + pos.x();
                img.pixels[k] = [r, g, b];
            },
        )
        .with_context(|| format!("cannot read {} as an RGB EXR", path.display()))?;
        return Ok(img.layer_data.channel_data.pixels);
    }
    let reader = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .with_context(|| format!("cannot open {}", path.display()))?;
    let (w, h) = reader
        .into_dimensions()
        .with_context(|| format!("cannot read {}", path.display()))?;
    if let Some(e) = too_big(w as usize, h as usize) {
        return Err(e);
    }
    let img = image::ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .with_context(|| format!("cannot open {}", path.display()))?
        .decode()
        .with_context(|| format!("cannot decode {}", path.display()))?;
    let is_hdr = matches!(ext.as_str(), "hdr" | "pic");
    let rgb = img.to_rgb32f();
    let pixels = rgb
        .pixels()
        .map(|p| {
            if is_hdr {
                [p[0], p[1], p[2]]
            } else {
                // 8/16-bit pictures are sRGB-encoded.
                [p[0], p[1], p[2]].map(crate::wif::srgb_to_linear)
            }
        })
        .collect();
    Ok(RgbImage {
        width: w as usize,
        height: h as usize,
        pixels,
    })
}

/// Write a linear RGB picture as Radiance `.hdr` (used for generated environment maps).
pub fn write_hdr(path: &Path, img: &RgbImage) -> Result<()> {
    write_atomically(path, Format::Hdr, |tmp| {
        let file =
            fs::File::create(tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let enc = image::codecs::hdr::HdrEncoder::new(std::io::BufWriter::new(file));
        let px: Vec<image::Rgb<f32>> = img.pixels.iter().map(|p| image::Rgb(*p)).collect();
        enc.encode(&px, img.width, img.height)
            .with_context(|| format!("cannot write {}", path.display()))
    })
}

/// Write an 8-bit grey PNG atomically (generated pattern pictures).
pub fn write_grey_png(path: &Path, width: usize, height: usize, grey: &[u8]) -> Result<()> {
    write_png8(path, width, height, grey, image::ExtendedColorType::L8)
}

/// Read any picture as 8-bit grey: `(width, height, pixels)`.
pub fn read_grey_png(path: &Path) -> Result<(usize, usize, Vec<u8>)> {
    let img = image::open(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .to_luma8();
    let (w, h) = img.dimensions();
    Ok((w as usize, h as usize, img.into_raw()))
}

/// What [`read_exr`] returns: width, height, channels `(name, values)`, text attributes.
pub type ExrContents = (usize, usize, Vec<(String, Vec<f32>)>, Vec<(String, String)>);

/// An EXR as woven writes it: its first layer, every channel, every attribute.
pub type ExrImage = exr::image::Image<exr::image::Layer<AnyChannels<FlatSamples>>>;

/// Read the first layer of an EXR file, every channel and attribute (a render or a part).
pub fn read_exr_image(path: &Path) -> Result<ExrImage> {
    read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .with_context(|| format!("cannot read {}", path.display()))
}

/// Read back an EXR written by [`write_exr`]: size, channels (sorted by name) and the text
/// attributes, with the lines of [`METADATA_ATTRIBUTE`] as `(key, value)` pairs.
pub fn read_exr(path: &Path) -> Result<ExrContents> {
    let img = read_exr_image(path)?;
    let size = img.layer_data.size;
    let channels = img
        .layer_data
        .channel_data
        .list
        .iter()
        .map(|c| {
            let v = match &c.sample_data {
                FlatSamples::F32(v) => v.clone(),
                FlatSamples::F16(v) => v.iter().map(|x| x.to_f32()).collect(),
                FlatSamples::U32(v) => v.iter().map(|x| *x as f32).collect(),
            };
            (c.name.to_string(), v)
        })
        .collect();
    let mut attrs = Vec::new();
    for (k, v) in &img.layer_data.attributes.other {
        let AttributeValue::Text(t) = v else { continue };
        let (k, t) = (k.to_string(), t.to_string());
        if k == METADATA_ATTRIBUTE {
            for line in t.lines() {
                if let Some((a, b)) = line.split_once(" = ") {
                    attrs.push((a.to_string(), b.to_string()));
                }
            }
        } else {
            attrs.push((k, t));
        }
    }
    Ok((size.width(), size.height(), channels, attrs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("woven-cli-{name}-{}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn exr_round_trip_keeps_layout_channels_and_metadata() {
        // 37x19 so that x/y mix-ups show.
        let (w, h) = (37, 19);
        let beauty: Vec<f32> = (0..w * h)
            .flat_map(|k| {
                let (x, y) = ((k % w) as f32, (k / w) as f32);
                [x, y, x + y, 1.0]
            })
            .collect();
        let normal: Vec<f32> = (0..w * h)
            .flat_map(|k| [k as f32, -(k as f32), 0.5])
            .collect();
        let depth: Vec<f32> = (0..w * h).map(|k| 100.0 + k as f32).collect();
        let img = OutputImage {
            width: w,
            height: h,
            layers: vec![
                Layer::new("", &["R", "G", "B", "A"], beauty),
                Layer::new("N", &["X", "Y", "Z"], normal),
                Layer::new("", &["Z"], depth),
            ],
            metadata: vec![("woven.samples".into(), "16".into())],
            ..OutputImage::default()
        };
        let dir = tmpdir("exr");
        let path = dir.join("t.exr");
        write_exr(&path, &img).unwrap();
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        let back = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_file(&path)
            .unwrap();
        let names: Vec<String> = back
            .layer_data
            .channel_data
            .list
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        assert_eq!(names, ["A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z"]);
        let get = |name: &str, x: usize, y: usize| {
            let ch = back
                .layer_data
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap();
            match &ch.sample_data {
                FlatSamples::F32(v) => v[y * w + x],
                _ => panic!("not f32"),
            }
        };
        assert_eq!(get("R", 30, 2), 30.0);
        assert_eq!(get("G", 30, 2), 2.0);
        assert_eq!(get("B", 5, 17), 22.0);
        assert_eq!(get("N.Y", 3, 1), -40.0);
        assert_eq!(get("Z", 0, 18), 100.0 + (18 * w) as f32);
        let meta = back
            .layer_data
            .attributes
            .other
            .get(&Text::from(METADATA_ATTRIBUTE))
            .unwrap();
        assert_eq!(
            meta,
            &AttributeValue::Text(Text::from("woven.samples = 16"))
        );
        assert_eq!(
            read_exr(&path).unwrap().3,
            [("woven.samples".to_string(), "16".to_string())]
        );
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn tone_curves() {
        assert!((linear_to_srgb(0.5) - 0.7354).abs() < 1e-4);
        assert_eq!(tone_map(0.0, 0.0, ToneCurve::Srgb), 0);
        assert_eq!(tone_map(1.0, 0.0, ToneCurve::Srgb), 255);
        assert_eq!(tone_map(4.0, 0.0, ToneCurve::Srgb), 255);
        assert_eq!(tone_map(f32::NAN, 0.0, ToneCurve::Filmic), 0);
        assert_eq!(tone_map(-1.0, 0.0, ToneCurve::Filmic), 0);
        // One stop of exposure doubles the linear value.
        assert_eq!(
            tone_map(0.25, 1.0, ToneCurve::Srgb),
            tone_map(0.5, 0.0, ToneCurve::Srgb)
        );
        // The filmic curve is monotonic, keeps highlights below white for a while and saturates.
        let f: Vec<u8> = [0.01, 0.1, 0.5, 1.0, 2.0, 8.0, 1e4]
            .iter()
            .map(|&c| tone_map(c, 0.0, ToneCurve::Filmic))
            .collect();
        assert!(f.windows(2).all(|p| p[0] <= p[1]), "{f:?}");
        assert!(f[3] < 255 && f[6] == 255, "{f:?}");
    }

    #[test]
    fn atomic_write_leaves_old_file_on_failure_and_png_round_trips() {
        let dir = tmpdir("atomic");
        let p = dir.join("a.png");
        write_png_rgb8(&p, 2, 1, &[255, 0, 0, 0, 0, 255]).unwrap();
        let r = write_atomically(&p, Format::Png, |tmp| {
            fs::write(tmp, b"partial")?;
            bail!("interrupted")
        });
        assert!(r.is_err());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        let back = image::open(&p).unwrap().to_rgb8();
        assert_eq!(back.get_pixel(0, 0).0, [255, 0, 0]);
        assert_eq!(back.get_pixel(1, 0).0, [0, 0, 255]);
        assert!(write_png_rgb8(&dir.join("missing/x.png"), 1, 1, &[0, 0, 0]).is_err());
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn hdr_and_exr_environment_maps_read_back() {
        let dir = tmpdir("env");
        let img = RgbImage {
            width: 4,
            height: 2,
            pixels: (0..8).map(|k| [k as f32, 0.5, 2.0]).collect(),
        };
        let p = dir.join("sky.hdr");
        write_hdr(&p, &img).unwrap();
        let back = read_rgb(&p).unwrap();
        assert_eq!((back.width, back.height), (4, 2));
        for (a, b) in back.pixels.iter().zip(&img.pixels) {
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() <= 0.01 * b[c].max(0.5), "{a:?} {b:?}");
            }
        }
        let e = dir.join("sky.exr");
        let out = OutputImage {
            width: 4,
            height: 2,
            layers: vec![Layer::new(
                "",
                &["R", "G", "B"],
                img.pixels.iter().flatten().copied().collect(),
            )],
            metadata: vec![],
            ..OutputImage::default()
        };
        write_exr(&e, &out).unwrap();
        assert_eq!(read_rgb(&e).unwrap(), img);
        assert!(
            read_rgb(&dir.join("none.hdr"))
                .unwrap_err()
                .to_string()
                .contains("none.hdr")
        );
        fs::remove_dir_all(dir).unwrap();
    }
}
