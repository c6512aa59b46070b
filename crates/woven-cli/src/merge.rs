//! `woven merge`: the parts of a split render (crops and sample ranges, see [`crate::part`])
//! combined into the full image, bit for bit the image one `woven render` writes.
//!
//! A crop rendered for all its samples is copied; a crop split into sample ranges is resolved
//! from the parts' exact sums added together, with the renderer's own resolve
//! ([`woven_render::film::mean`]). Every check names the part file and what differs: the scene
//! hash, the settings, the build, a part that stopped early, overlapping crops or sample
//! ranges, pixels or samples that no part holds.

use std::fmt::Write as _;

use anyhow::Result;
use woven_render::Crop;
use woven_render::film::{ExactSum, alpha, mean};

use crate::args::MergeArgs;
use crate::image_io::{Layer, OutputImage, write_exr_to};
use crate::outputs::{self, Format, InputFile};
use crate::part::{
    BUILD_KEY, PartFile, SAMPLES_KEY, SCENE_KEY, SETTINGS_KEY, hits_channel, sum_at,
};
use crate::say;
use crate::user_error::UserError;

/// `woven merge`.
pub fn merge_cmd(a: &MergeArgs) -> Result<()> {
    let inputs: Vec<InputFile> = a
        .parts
        .iter()
        .map(|p| InputFile {
            path: p.clone(),
            named_at: "a part to merge".into(),
        })
        .collect();
    let mut outs = outputs::plan(
        &[outputs::Request {
            flag: "-o",
            path: a.output.clone(),
            format: Format::Exr,
        }],
        &inputs,
    )?;
    let mut parts = Vec::with_capacity(a.parts.len());
    for p in &a.parts {
        parts.push(PartFile::read(p).map_err(|e| UserError(format!("{e:#}")))?);
    }
    let img = merge(&parts).map_err(UserError)?;
    let line = format!(
        "{}: merged {} parts ({}x{}, {} spp)",
        a.output.display(),
        parts.len(),
        img.width,
        img.height,
        parts[0].get("woven.spp_requested").unwrap_or("?")
    );
    drop(parts);
    outs.remove(0).commit(|t| write_exr_to(t, img))?;
    say!("{line}");
    Ok(())
}

fn show(c: &Crop) -> String {
    format!("{},{},{},{}", c.x0, c.y0, c.x1, c.y1)
}

/// A part's checked header: its sample range and the values all parts share.
struct Header<'a> {
    part: &'a PartFile,
    first: u32,
    end: u32,
}

/// Check every part's header against the first's.
fn headers(parts: &[PartFile]) -> Result<(Vec<Header<'_>>, u32), String> {
    let mut out = Vec::with_capacity(parts.len());
    let reference = &parts[0];
    let mut spp = 0;
    for p in parts {
        let name = p.path.display();
        for key in [SCENE_KEY, SETTINGS_KEY, BUILD_KEY, SAMPLES_KEY] {
            if p.get(key).is_none() {
                return Err(format!(
                    "{name}: not a part of a split render (no {key} in its header); render \
                     parts with `woven render --crop` or `--samples`"
                ));
            }
        }
        if p.get("woven.stopped_early") != Some("false") {
            return Err(format!(
                "{name}: the render stopped early (woven.stopped_early = {}, {} samples per \
                 pixel of its range {}); render this part again",
                p.get("woven.stopped_early").unwrap_or("missing"),
                p.get("woven.samples").unwrap_or("?"),
                p.get(SAMPLES_KEY).unwrap_or("?")
            ));
        }
        for (key, what) in [
            (
                SCENE_KEY,
                "a different scene (the scene file or a file it reads differs)",
            ),
            (SETTINGS_KEY, "different settings"),
            (BUILD_KEY, "a different woven build"),
        ] {
            let (a, b) = (p.get(key), reference.get(key));
            if a != b {
                return Err(format!(
                    "{name}: rendered with {what} than {}: {key} = {} there, {} here",
                    reference.path.display(),
                    b.unwrap_or(""),
                    a.unwrap_or("")
                ));
            }
        }
        if p.full != reference.full {
            return Err(format!(
                "{name}: the full image is {}x{}, {} has {}x{}",
                p.full.0,
                p.full.1,
                reference.path.display(),
                reference.full.0,
                reference.full.1
            ));
        }
        let range = p.get(SAMPLES_KEY).unwrap_or("");
        let parsed = crate::args::parse_samples(range).ok();
        let part_spp = p
            .get("woven.spp_requested")
            .and_then(|s| s.parse::<u32>().ok());
        let (Some((first, end)), Some(n)) = (parsed, part_spp) else {
            return Err(format!(
                "{name}: unreadable {SAMPLES_KEY} `{range}` or woven.spp_requested"
            ));
        };
        if end > n {
            return Err(format!("{name}: samples {first}..{end} reach past spp {n}"));
        }
        spp = n;
        out.push(Header {
            part: p,
            first,
            end,
        });
    }
    Ok((out, spp))
}

/// Merge checked parts into the full image (see the module docs); the message of the first
/// problem otherwise.
pub fn merge(parts: &[PartFile]) -> Result<OutputImage, String> {
    if parts.is_empty() {
        return Err("no parts to merge".into());
    }
    let (heads, spp) = headers(parts)?;
    let (w, h) = parts[0].full;
    // Group by crop; each group's sample ranges must tile 0..spp.
    let mut groups: Vec<(Crop, Vec<&Header<'_>>)> = Vec::new();
    for hd in &heads {
        match groups.iter_mut().find(|(c, _)| *c == hd.part.crop) {
            Some((_, g)) => g.push(hd),
            None => groups.push((hd.part.crop, vec![hd])),
        }
    }
    for (crop, g) in &mut groups {
        g.sort_by_key(|hd| (hd.first, hd.end));
        let mut next = 0u32;
        let mut last: Option<&Header<'_>> = None;
        for hd in g.iter() {
            if hd.first < next {
                let prev = last.map(|l| l.part.path.display().to_string());
                return Err(format!(
                    "{} and {} both hold samples {}..{} of the pixels {}: the sample ranges \
                     overlap",
                    prev.unwrap_or_default(),
                    hd.part.path.display(),
                    hd.first,
                    next.min(hd.end),
                    show(crop)
                ));
            }
            if hd.first > next {
                return Err(format!(
                    "samples {next}..{} of the pixels {} are in no part (the next part, {}, \
                     starts at {})",
                    hd.first,
                    show(crop),
                    hd.part.path.display(),
                    hd.first
                ));
            }
            next = hd.end;
            last = Some(hd);
        }
        if next < spp {
            return Err(format!(
                "samples {next}..{spp} of the pixels {} are in no part (the last part, {}, \
                 ends at {next})",
                show(crop),
                last.map(|l| l.part.path.display().to_string())
                    .unwrap_or_default()
            ));
        }
    }
    // The crops must not overlap and must cover the image.
    for (i, (a, ga)) in groups.iter().enumerate() {
        for (b, gb) in &groups[i + 1..] {
            let (x0, y0) = (a.x0.max(b.x0), a.y0.max(b.y0));
            let (x1, y1) = (a.x1.min(b.x1), a.y1.min(b.y1));
            if x0 < x1 && y0 < y1 {
                return Err(format!(
                    "{} (pixels {}) and {} (pixels {}) overlap in the pixels {x0},{y0},{x1},{y1}",
                    ga[0].part.path.display(),
                    show(a),
                    gb[0].part.path.display(),
                    show(b)
                ));
            }
        }
    }
    let area: u64 = groups
        .iter()
        .map(|(c, _)| c.width() as u64 * c.height() as u64)
        .sum();
    if area != w as u64 * h as u64 {
        let mut covered = vec![false; w as usize * h as usize];
        for (c, _) in &groups {
            for y in c.y0..c.y1 {
                for x in c.x0..c.x1 {
                    covered[(y * w + x) as usize] = true;
                }
            }
        }
        let k = covered.iter().position(|&c| !c).unwrap_or(0) as u32;
        return Err(format!(
            "the parts leave {} of the {w}x{h} pixels uncovered, e.g. pixel ({}, {}); add a \
             part for them",
            w as u64 * h as u64 - area,
            k % w,
            k / w
        ));
    }
    // Every part has the same channels.
    let names: Vec<&str> = parts[0].floats.iter().map(|(n, _)| n.as_str()).collect();
    for p in parts {
        let these: Vec<&str> = p.floats.iter().map(|(n, _)| n.as_str()).collect();
        if these != names {
            return Err(format!(
                "{}: channels {} differ from those of {} ({})",
                p.path.display(),
                these.join(","),
                parts[0].path.display(),
                names.join(",")
            ));
        }
    }
    let mut planes = vec![vec![0.0f32; w as usize * h as usize]; names.len()];
    for (crop, g) in &groups {
        if g.len() == 1 {
            for (plane, (_, v)) in planes.iter_mut().zip(&g[0].part.floats) {
                place(plane, crop, w, |p| v[p]);
            }
            continue;
        }
        for (plane, name) in planes.iter_mut().zip(&names) {
            if *name == "A" {
                let mut hits = Vec::with_capacity(g.len());
                for hd in g {
                    hits.push(
                        hd.part
                            .uint(&hits_channel())
                            .ok_or_else(|| missing(hd, name))?,
                    );
                }
                place(plane, crop, w, |p| {
                    alpha(hits.iter().map(|v| v[p]).sum(), spp)
                });
            } else {
                let mut sums = Vec::with_capacity(g.len());
                for hd in g {
                    sums.push(hd.part.sum_planes(name).ok_or_else(|| missing(hd, name))?);
                }
                place(plane, crop, w, |p| {
                    let mut s = ExactSum::ZERO;
                    for planes in &sums {
                        s.add(&sum_at(planes, p));
                    }
                    mean(&s, spp)
                });
            }
        }
    }
    let first = &parts[0];
    let dropped: u64 = parts
        .iter()
        .filter_map(|p| p.get("woven.non_finite_dropped")?.parse::<u64>().ok())
        .sum();
    let mut metadata: Vec<(String, String)> = vec![
        ("woven.samples".into(), spp.to_string()),
        ("woven.spp_requested".into(), spp.to_string()),
        (
            "woven.seed".into(),
            first.get("woven.seed").unwrap_or("").to_string(),
        ),
        ("woven.stopped_early".into(), "false".into()),
        ("woven.non_finite_dropped".into(), dropped.to_string()),
        (SAMPLES_KEY.into(), format!("0..{spp}")),
    ];
    for key in [SCENE_KEY, SETTINGS_KEY, BUILD_KEY] {
        metadata.push((key.into(), first.get(key).unwrap_or("").to_string()));
    }
    let layers = names
        .iter()
        .zip(planes)
        .map(|(name, plane)| {
            let (layer, channel) = name.rsplit_once('.').unwrap_or(("", name));
            Layer::new(layer, &[channel], plane)
        })
        .collect();
    Ok(OutputImage {
        width: w as usize,
        height: h as usize,
        layers,
        metadata,
        window: Some([0, 0, w as usize, h as usize]),
        u32_channels: Vec::new(),
    })
}

/// Set the pixels of `crop` in the full-image `plane` (width `w`) to `f(index in the crop)`.
fn place(plane: &mut [f32], crop: &Crop, w: u32, f: impl Fn(usize) -> f32) {
    let cw = crop.width() as usize;
    for y in crop.y0..crop.y1 {
        for x in crop.x0..crop.x1 {
            let p = (y - crop.y0) as usize * cw + (x - crop.x0) as usize;
            plane[(y * w + x) as usize] = f(p);
        }
    }
}

fn missing(hd: &Header<'_>, channel: &str) -> String {
    let mut m = String::new();
    let _ = write!(
        m,
        "{}: holds samples {}..{} but not their exact sums of channel {channel} (woven_sum.*); \
         render it again with --samples {}..{}",
        hd.part.path.display(),
        hd.first,
        hd.end,
        hd.first,
        hd.end
    );
    m
}
