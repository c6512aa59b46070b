//! A part of a split render (`woven render --crop` / `--samples`): the header that says where
//! it comes from and what it holds, the exact sums it carries, and reading it back for
//! `woven merge`.
//!
//! Header keys (in the EXR's `woven` text attribute, beside `woven.samples`, `woven.seed`,
//! `woven.stopped_early`, ...):
//! - [`SCENE_KEY`]: SHA-256 over the scene file and every file it reads, in the order the scene
//!   names them (meshes, pattern files, WIF drafts, pattern pictures, environment maps);
//! - [`SETTINGS_KEY`]: every render setting that changes a pixel (size, spp, seed, depth,
//!   filter, AOVs, null events, Russian roulette, strategy); threads, tile size and the time
//!   budget do not change pixels and are left out;
//! - [`BUILD_KEY`]: the woven version and the SHA-256 of the executable that rendered it;
//! - [`SAMPLES_KEY`]: the part's sample indices `A..B`.
//!
//! The crop is the EXR data window inside the display window (the full image). A part whose
//! range is not all of `0..spp` also carries the exact per-pixel sums: for each summed channel
//! `C` (beauty `R`, `G`, `B`, then each AOV channel) the ten 32-bit words of its
//! [`ExactSum`] as `u32` channels `woven_sum.C.0` ... `woven_sum.C.9` (least significant
//! first), and the hit counts (the alpha sums) as `woven_sum.A`.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{Context, Result, anyhow};
use exr::prelude::*;
use woven_render::film::{ExactSum, LIMBS};
use woven_render::{Crop, Film, RenderSettings};

use crate::convert::Parsed;
use crate::image_io::{METADATA_ATTRIBUTE, OutputImage, read_exr_image};
use crate::sha256::{self, Sha256};

/// Header key of the scene hash.
pub const SCENE_KEY: &str = "woven.scene_sha256";
/// Header key of the settings that change pixels.
pub const SETTINGS_KEY: &str = "woven.settings";
/// Header key of the woven build.
pub const BUILD_KEY: &str = "woven.build";
/// Header key of the part's sample range `A..B`.
pub const SAMPLES_KEY: &str = "woven.part.samples";
/// Prefix of the exact-sum channels.
pub const SUM_PREFIX: &str = "woven_sum.";
/// 32-bit words per exact sum.
pub const WORDS: usize = 2 * LIMBS;

/// Where a part comes from: the three header values every part of one image shares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Provenance {
    /// [`SCENE_KEY`].
    pub scene: String,
    /// [`SETTINGS_KEY`].
    pub settings: String,
    /// [`BUILD_KEY`].
    pub build: String,
}

impl Provenance {
    /// The provenance of rendering `parsed` with `settings` from camera `camera` (`--camera`;
    /// `None`: `[camera]`) by this executable.
    pub fn of(
        parsed: &Parsed,
        settings: &RenderSettings,
        camera: Option<&str>,
    ) -> Result<Provenance> {
        let mut h = Sha256::default();
        for f in crate::convert::input_files(parsed) {
            sha256::file(&f.path, &mut h)
                .with_context(|| format!("cannot hash {} ({})", f.path.display(), f.named_at))?;
        }
        Ok(Provenance {
            scene: h.hex(),
            settings: settings_text(settings, camera),
            build: build_id()?.to_string(),
        })
    }

    /// The header entries.
    pub fn metadata(&self) -> [(String, String); 3] {
        [
            (SCENE_KEY.into(), self.scene.clone()),
            (SETTINGS_KEY.into(), self.settings.clone()),
            (BUILD_KEY.into(), self.build.clone()),
        ]
    }
}

/// Every setting that changes a pixel, as one line: the render settings and the camera chosen
/// by name (the scene's hash covers the cameras themselves).
pub fn settings_text(s: &RenderSettings, camera: Option<&str>) -> String {
    let aovs: Vec<&str> = s.aovs.iter().map(|a| a.key()).collect();
    format!(
        "{}x{} spp={} seed={} max_depth={} filter={:?} aov={} max_null_events={} \
         russian_roulette_depth={} strategy={:?} camera={}",
        s.width,
        s.height,
        s.spp,
        s.seed,
        s.max_depth,
        s.filter,
        aovs.join(","),
        s.max_null_events,
        s.russian_roulette_depth,
        s.strategy,
        camera.unwrap_or("[camera]")
    )
}

/// `woven VERSION sha256:HASH` of the running executable (hashed once per process).
pub fn build_id() -> Result<&'static str> {
    static ID: OnceLock<std::result::Result<String, String>> = OnceLock::new();
    let id = ID.get_or_init(|| {
        let exe =
            std::env::current_exe().map_err(|e| format!("cannot find the executable: {e}"))?;
        let mut h = Sha256::default();
        sha256::file(&exe, &mut h).map_err(|e| format!("cannot hash {}: {e}", exe.display()))?;
        Ok(format!(
            "woven {} sha256:{}",
            env!("CARGO_PKG_VERSION"),
            h.hex()
        ))
    });
    id.as_deref().map_err(|e| anyhow!("{e}"))
}

/// The summed channels' names in the order of [`Film::sums`]: `R`, `G`, `B`, then the AOV
/// channels (`albedo.R`, `N.X`, `Z`, ...).
pub fn summed_channel_names(film: &Film) -> Vec<String> {
    let mut names: Vec<String> = ["R", "G", "B"].iter().map(|c| c.to_string()).collect();
    for a in &film.aovs {
        for c in a.aov.channel_names() {
            names.push(if a.aov.name().is_empty() {
                c.to_string()
            } else {
                format!("{}.{c}", a.aov.name())
            });
        }
    }
    names
}

/// The name of word `k` of the exact sum of channel `channel`.
pub fn sum_channel(channel: &str, k: usize) -> String {
    format!("{SUM_PREFIX}{channel}.{k}")
}

/// The name of the hit-count channel.
pub fn hits_channel() -> String {
    format!("{SUM_PREFIX}A")
}

/// Make `img` (a render's output image) a part: its window in the full image, the header, and
/// with `with_sums` the exact sums (moved out of `film`, whose sums are left empty).
pub fn mark_part(
    img: &mut OutputImage,
    film: &mut Film,
    s: &RenderSettings,
    provenance: &Provenance,
    with_sums: bool,
) {
    img.window = Some([
        film.x0 as usize,
        film.y0 as usize,
        s.width as usize,
        s.height as usize,
    ]);
    let (a, b) = s.samples();
    img.metadata.extend(provenance.metadata());
    img.metadata.push((SAMPLES_KEY.into(), format!("{a}..{b}")));
    if !with_sums {
        return;
    }
    let names = summed_channel_names(film);
    let ch = names.len();
    let sums = std::mem::take(&mut film.sums);
    let npix = film.hits.len();
    for (c, name) in names.iter().enumerate() {
        for k in 0..WORDS {
            let plane = (0..npix)
                .map(|p| (sums[p * ch + c].limbs[k / 2] >> (32 * (k % 2))) as u32)
                .collect();
            img.u32_channels.push((sum_channel(name, k), plane));
        }
    }
    drop(sums);
    img.u32_channels
        .push((hits_channel(), std::mem::take(&mut film.hits)));
}

/// The exact sum at pixel `p` of the word planes `planes` (see [`PartFile::sum_planes`]).
pub fn sum_at(planes: &[&[u32]; WORDS], p: usize) -> ExactSum {
    let mut s = ExactSum::ZERO;
    for (k, plane) in planes.iter().enumerate() {
        s.limbs[k / 2] |= (plane[p] as u64) << (32 * (k % 2));
    }
    s
}

/// A part read back.
#[derive(Clone, Debug)]
pub struct PartFile {
    /// The file.
    pub path: PathBuf,
    /// Size of the full image (the display window).
    pub full: (u32, u32),
    /// The pixels it holds (the data window).
    pub crop: Crop,
    /// The `woven` header entries.
    pub meta: Vec<(String, String)>,
    /// Float channels `(name, values)`, sorted by name.
    pub floats: Vec<(String, Vec<f32>)>,
    /// Unsigned channels `(name, values)`, sorted by name.
    pub uints: Vec<(String, Vec<u32>)>,
}

impl PartFile {
    /// Read a part (any EXR written by woven; the checks are the merge's).
    pub fn read(path: &Path) -> Result<PartFile> {
        let img = read_exr_image(path)?;
        let dw = img.attributes.display_window;
        let pos = img.layer_data.attributes.layer_position;
        let size = img.layer_data.size;
        let bad = || anyhow!("{}: the data window lies outside the image", path.display());
        if dw.position != Vec2(0, 0) || pos.0 < 0 || pos.1 < 0 {
            return Err(bad());
        }
        let crop = Crop {
            x0: pos.0 as u32,
            y0: pos.1 as u32,
            x1: pos.0 as u32 + size.0 as u32,
            y1: pos.1 as u32 + size.1 as u32,
        };
        let full = (dw.size.0 as u32, dw.size.1 as u32);
        if crop.x1 > full.0 || crop.y1 > full.1 {
            return Err(bad());
        }
        let mut floats = Vec::new();
        let mut uints = Vec::new();
        for c in &img.layer_data.channel_data.list {
            let name = c.name.to_string();
            match &c.sample_data {
                FlatSamples::F32(v) => floats.push((name, v.clone())),
                FlatSamples::F16(v) => floats.push((name, v.iter().map(|x| x.to_f32()).collect())),
                FlatSamples::U32(v) => uints.push((name, v.clone())),
            }
        }
        let mut meta = Vec::new();
        if let Some(AttributeValue::Text(t)) = img
            .layer_data
            .attributes
            .other
            .get(&Text::from(METADATA_ATTRIBUTE))
        {
            for line in t.to_string().lines() {
                if let Some((a, b)) = line.split_once(" = ") {
                    meta.push((a.to_string(), b.to_string()));
                }
            }
        }
        Ok(PartFile {
            path: path.to_path_buf(),
            full,
            crop,
            meta,
            floats,
            uints,
        })
    }

    /// A header value.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.meta
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The word planes of the exact sums of channel `name`, if the part has them all.
    pub fn sum_planes(&self, name: &str) -> Option<[&[u32]; WORDS]> {
        let mut planes: [&[u32]; WORDS] = [&[]; WORDS];
        for (k, p) in planes.iter_mut().enumerate() {
            *p = self.uint(&sum_channel(name, k))?;
        }
        Some(planes)
    }

    /// An unsigned channel.
    pub fn uint(&self, name: &str) -> Option<&[u32]> {
        self.uints
            .binary_search_by(|(n, _)| n.as_str().cmp(name))
            .ok()
            .map(|i| self.uints[i].1.as_slice())
    }
}
