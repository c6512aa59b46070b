//! `pattern = { ... }` of a woven material: one source (named weave, preset generator, rows,
//! text file, WIF, picture), then the transpose and invert options.

use toml::Spanned;
use woven_core::{Face, WeavePattern};

use super::Cx;
use crate::diag::suggest;
use crate::image_pattern::{GreyImage, ImagePatternOptions, pattern_from_image};
use crate::scene_file::{Opt, PatternDesc};
use crate::weaves;
use crate::wif::Wif;

/// The pattern of a woven material plus per-yarn colours from a WIF file (if any).
pub struct LoadedPattern {
    /// The pattern.
    pub pattern: WeavePattern,
    /// Warp colours per end (WIF).
    pub warp_colours: Vec<[f32; 3]>,
    /// Weft colours per pick (WIF).
    pub weft_colours: Vec<[f32; 3]>,
}

/// Build the pattern of `pattern = { ... }`; errors are recorded in `cx`.
pub(super) fn pattern(
    cx: &mut Cx<'_>,
    ps: &Spanned<PatternDesc>,
    key: &str,
) -> Option<LoadedPattern> {
    let p = ps.get_ref();
    let k = |s: &str| format!("{key}.{s}");
    let sources: Vec<&str> = [
        ("name", p.name.is_some()),
        ("preset", p.preset.is_some()),
        ("rows", p.rows.is_some()),
        ("file", p.file.is_some()),
        ("wif", p.wif.is_some()),
        ("image", p.image.is_some()),
    ]
    .iter()
    .filter(|(_, on)| *on)
    .map(|(n, _)| *n)
    .collect();
    if sources.len() != 1 {
        cx.err_help(
            ps,
            key,
            if sources.is_empty() {
                "the pattern gives no source".to_string()
            } else {
                format!(
                    "the pattern gives {} sources ({}); give exactly one",
                    sources.len(),
                    sources.join(", ")
                )
            },
            "one of `name`, `preset`, `rows`, `file`, `wif`, `image`",
        );
        return None;
    }
    let mut warp_colours = Vec::new();
    let mut weft_colours = Vec::new();
    let faces = [("warp", Face::Warp), ("weft", Face::Weft)];
    let face = cx.pick(&p.face, &k("face"), &faces, Face::Warp);
    let mut pat = match sources[0] {
        "name" => {
            let n = p.name.as_ref()?;
            cx.ok(weaves::named(n.get_ref()), n, &k("name"))?
        }
        "preset" => {
            let pr = p.preset.as_ref()?;
            let get = |v: &Opt<u32>, d: u32| v.as_ref().map_or(d, |x| *x.get_ref());
            let r = match pr.get_ref().as_str() {
                "plain" => Ok(WeavePattern::plain()),
                "basket" => WeavePattern::basket(get(&p.n, 2) as usize),
                "twill" => {
                    WeavePattern::twill(get(&p.up, 2), get(&p.down, 2), get(&p.shift, 1), face)
                }
                "satin" => {
                    let n = get(&p.n, 5);
                    WeavePattern::satin(
                        n,
                        get(&p.shift, weaves::default_satin_move(n).unwrap_or(2)),
                        face,
                    )
                }
                other => {
                    cx.err_help(
                        pr,
                        &k("preset"),
                        format!("unknown preset `{other}`"),
                        suggest(other, &["plain", "basket", "twill", "satin"]),
                    );
                    return None;
                }
            };
            cx.ok(r, pr, &k("preset"))?
        }
        "rows" => {
            let rows = p.rows.as_ref()?;
            cx.ok(
                WeavePattern::parse(&rows.get_ref().join("\n")),
                rows,
                &k("rows"),
            )?
        }
        "file" => {
            let f = p.file.as_ref()?;
            let path = cx.file(f, &k("file"))?;
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()));
            let text = cx.ok(text, f, &k("file"))?;
            let parsed = WeavePattern::parse(&text).map_err(|e| format!("{}: {e}", path.display()));
            cx.ok(parsed, f, &k("file"))?
        }
        "wif" => {
            let f = p.wif.as_ref()?;
            let path = cx.file(f, &k("wif"))?;
            let w = cx.ok(Wif::read(&path), f, &k("wif"))?;
            if p.wif_colours.as_ref().is_none_or(|b| *b.get_ref()) {
                warp_colours = w.warp_colours.iter().flatten().copied().collect();
                weft_colours = w.weft_colours.iter().flatten().copied().collect();
            }
            cx.ok(w.pattern(), f, &k("wif"))?
        }
        _ => {
            let f = p.image.as_ref()?;
            let path = cx.file(f, &k("image"))?;
            let mut opts = ImagePatternOptions::new();
            if let Some(fill) = &p.fill {
                let mut v = Vec::new();
                for n in fill.get_ref() {
                    v.extend(cx.ok(weaves::named(n), fill, &k("fill")));
                }
                opts.fill = v;
            }
            if let Some(m) = &p.max_float {
                opts.max_float = *m.get_ref() as usize;
            }
            if let Some(s) = &p.size {
                let [r, c] = *s.get_ref();
                let max = woven_core::MAX_SIDE as u32;
                if r == 0 || c == 0 || r > max || c > max {
                    cx.err(
                        s,
                        &k("size"),
                        format!("{r}x{c}: each side must be in 1..={max}"),
                    );
                    return None;
                }
                opts.size = Some((r as usize, c as usize));
            }
            if let Some(u) = &p.upright {
                opts.upright = *u.get_ref();
            }
            let img = cx.ok(GreyImage::read(&path), f, &k("image"))?;
            cx.ok(pattern_from_image(&img, &opts), f, &k("image"))?.0
        }
    };
    if p.transpose.as_ref().is_some_and(|b| *b.get_ref()) {
        pat = pat.transpose();
        std::mem::swap(&mut warp_colours, &mut weft_colours);
    }
    if p.invert.as_ref().is_some_and(|b| *b.get_ref()) {
        pat = pat.complement();
    }
    Some(LoadedPattern {
        pattern: pat,
        warp_colours,
        weft_colours,
    })
}
