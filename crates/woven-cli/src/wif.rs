//! WIF (Weaving Information File, version 1.1) reader.
//!
//! Reads `[WEAVING]` (`Shafts`, `Treadles`, `Rising Shed`), `[THREADING]`, `[TIEUP]`,
//! `[TREADLING]`, `[LIFTPLAN]`, `[COLOR PALETTE]` (`Entries`, `Range`), `[COLOR TABLE]`,
//! `[WARP COLORS]`, `[WEFT COLORS]` and the `Threads`/`Color` keys of `[WARP]` and `[WEFT]`.
//! Section and key names are case-insensitive; `;` starts a comment; CRLF line ends are accepted;
//! unknown or private sections are ignored. Multi-shaft threading (`3=1,5`) and multi-treadle
//! picks (`7=2,4`) are lists.
//!
//! Drawdown: warp end `e` is up on pick `p` when any shaft it is threaded on is lifted on that
//! pick, where the lifted shafts are the `[LIFTPLAN]` entry of the pick when the file has a
//! liftplan, else the union of the tie-ups of the pick's treadles. A sinking shed
//! (`Rising Shed=no`) lists the shafts that sink, so the drawdown is inverted (an unthreaded end
//! is then always up).
//!
//! Orientation (docs/model.md §3.1; paper §4.1): a WIF drawdown has warp ends as columns; [`Wif::pattern`]
//! transposes it, so pattern row `i` = warp end `i + 1`, column `j` = pick `j + 1`, 1 = warp up
//! (over).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use woven_core::{MAX_SIDE as MAX_PATTERN_SIDE, PatternError, WeavePattern};

/// Most shafts or treadles a file may declare.
pub const MAX_SHAFTS: usize = 4096;

/// A problem in a WIF file: the file, the section and the 1-based line (0: the whole file).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WifError {
    /// The file.
    pub path: PathBuf,
    /// The section (upper case, without brackets), empty if before any section.
    pub section: String,
    /// 1-based line number; 0 when the problem concerns the whole file.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for WifError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if !self.section.is_empty() {
            write!(f, ": [{}]", self.section)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for WifError {}

/// The weaving draft of a WIF file.
#[derive(Clone, Debug, PartialEq)]
pub struct Wif {
    /// Number of shafts.
    pub shafts: usize,
    /// Number of treadles (0 for a liftplan-only file).
    pub treadles: usize,
    /// Rising shed (`true`, the default) or sinking shed.
    pub rising_shed: bool,
    /// Shafts (0-based) each warp end (0-based) is threaded on; empty = unthreaded.
    pub threading: Vec<Vec<usize>>,
    /// Shafts (0-based) lifted on each pick (0-based), resolved through the tie-up or read
    /// directly from the liftplan.
    pub lifts: Vec<Vec<usize>>,
    /// Whether `lifts` came from `[LIFTPLAN]` (else from `[TREADLING]` and `[TIEUP]`).
    pub from_liftplan: bool,
    /// Colour of each warp end (linear RGB in `[0, 1]`), `None` where the file gives none.
    pub warp_colours: Vec<Option<[f32; 3]>>,
    /// Colour of each pick (linear RGB), `None` where the file gives none.
    pub weft_colours: Vec<Option<[f32; 3]>>,
}

/// One `key=value` line of a section.
#[derive(Clone, Debug)]
struct Entry {
    key: String,
    value: String,
    line: usize,
}

#[derive(Debug, Default)]
struct Section {
    line: usize,
    entries: Vec<Entry>,
}

struct Ctx<'a> {
    path: &'a Path,
    sections: BTreeMap<String, Section>,
}

impl Ctx<'_> {
    fn err(&self, section: &str, line: usize, message: impl Into<String>) -> WifError {
        WifError {
            path: self.path.to_path_buf(),
            section: section.to_string(),
            line,
            message: message.into(),
        }
    }

    fn section(&self, name: &str) -> Option<&Section> {
        self.sections.get(name)
    }

    fn value(&self, section: &str, key: &str) -> Option<&Entry> {
        self.section(section)?
            .entries
            .iter()
            .rev()
            .find(|e| e.key == key)
    }

    fn usize_value(&self, section: &str, key: &str, max: usize) -> Result<Option<usize>, WifError> {
        let Some(e) = self.value(section, key) else {
            return Ok(None);
        };
        let n: usize = e.value.trim().parse().map_err(|_| {
            self.err(
                section,
                e.line,
                format!("`{}` must be a whole number, got `{}`", e.key, e.value),
            )
        })?;
        if n > max {
            return Err(self.err(
                section,
                e.line,
                format!("`{}` = {n} is over the supported maximum {max}", e.key),
            ));
        }
        Ok(Some(n))
    }

    fn bool_value(&self, section: &str, key: &str) -> Result<Option<bool>, WifError> {
        let Some(e) = self.value(section, key) else {
            return Ok(None);
        };
        match e.value.trim().to_ascii_lowercase().as_str() {
            "yes" | "true" | "on" | "1" => Ok(Some(true)),
            "no" | "false" | "off" | "0" => Ok(Some(false)),
            other => Err(self.err(
                section,
                e.line,
                format!("`{}` must be yes or no, got `{other}`", e.key),
            )),
        }
    }

    /// An index section (`n=a,b,c`): entries by 1-based index, values as lists of numbers
    /// (0 = none). Indices above `max_index` and values above `max_value` are errors.
    fn index_lists(
        &self,
        section: &str,
        max_index: usize,
        max_value: usize,
        what: &str,
    ) -> Result<BTreeMap<usize, (Vec<usize>, usize)>, WifError> {
        let mut out = BTreeMap::new();
        let Some(sec) = self.section(section) else {
            return Ok(out);
        };
        for e in &sec.entries {
            let idx: usize = e.key.trim().parse().map_err(|_| {
                self.err(
                    section,
                    e.line,
                    format!("`{}` is not a thread number", e.key),
                )
            })?;
            if idx == 0 || idx > max_index {
                return Err(self.err(
                    section,
                    e.line,
                    format!("thread number {idx} is outside 1..={max_index}"),
                ));
            }
            let mut vals = Vec::new();
            for part in e.value.split(',') {
                let p = part.trim();
                if p.is_empty() {
                    continue;
                }
                let v: usize = p.parse().map_err(|_| {
                    self.err(section, e.line, format!("`{p}` is not a {what} number"))
                })?;
                if v > max_value {
                    return Err(self.err(
                        section,
                        e.line,
                        format!("{what} {v} is outside 1..={max_value}"),
                    ));
                }
                if v > 0 && !vals.contains(&(v - 1)) {
                    vals.push(v - 1);
                }
            }
            if let Some((_, first)) = out.insert(idx, (vals, e.line)) {
                return Err(self.err(
                    section,
                    e.line,
                    format!("entry {idx} appears twice (first on line {first})"),
                ));
            }
        }
        Ok(out)
    }
}

fn max_index<T>(m: &BTreeMap<usize, T>) -> usize {
    m.keys().next_back().copied().unwrap_or(0)
}

/// Split a WIF text into sections of `key=value` entries.
fn split_sections(path: &Path, text: &str) -> Result<BTreeMap<String, Section>, WifError> {
    let mut sections: BTreeMap<String, Section> = BTreeMap::new();
    let mut current: Option<String> = None;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (n, raw) in text.split('\n').enumerate() {
        let line_no = n + 1;
        let line = raw.trim_end_matches('\r');
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with(';') {
            continue;
        }
        if let Some(rest) = trimmed.strip_prefix('[') {
            let Some(name) = rest.split(']').next().filter(|_| rest.contains(']')) else {
                return Err(WifError {
                    path: path.to_path_buf(),
                    section: current.clone().unwrap_or_default(),
                    line: line_no,
                    message: format!("section header `{trimmed}` has no closing `]`"),
                });
            };
            let name = name.trim().to_ascii_uppercase();
            let sec = sections.entry(name.clone()).or_default();
            if sec.line == 0 {
                sec.line = line_no;
            }
            current = Some(name);
            continue;
        }
        let Some(section) = &current else {
            // Text before the first section header is not part of any section: ignore it.
            continue;
        };
        // Free-text sections may contain anything; only known sections are strict.
        let strict = KNOWN_SECTIONS.contains(&section.as_str());
        let content = if strict {
            trimmed.split(';').next().unwrap_or("").trim()
        } else {
            trimmed
        };
        if content.is_empty() {
            continue;
        }
        let Some((k, v)) = content.split_once('=') else {
            if strict {
                return Err(WifError {
                    path: path.to_path_buf(),
                    section: section.clone(),
                    line: line_no,
                    message: format!("expected `key=value`, got `{content}`"),
                });
            }
            continue;
        };
        sections
            .get_mut(section)
            .expect("current section exists")
            .entries
            .push(Entry {
                key: k.trim().to_ascii_lowercase(),
                value: v.trim().to_string(),
                line: line_no,
            });
    }
    Ok(sections)
}

const KNOWN_SECTIONS: &[&str] = &[
    "WEAVING",
    "WARP",
    "WEFT",
    "THREADING",
    "TIEUP",
    "TREADLING",
    "LIFTPLAN",
    "COLOR PALETTE",
    "COLOR TABLE",
    "WARP COLORS",
    "WEFT COLORS",
];

/// sRGB-encoded value in `[0, 1]` to linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Wif {
    /// Read a WIF file from disk.
    pub fn read(path: &Path) -> Result<Self, WifError> {
        let bytes = std::fs::read(path).map_err(|e| WifError {
            path: path.to_path_buf(),
            section: String::new(),
            line: 0,
            message: format!("cannot read the file: {e}"),
        })?;
        let text = String::from_utf8_lossy(&bytes);
        Self::parse(path, &text)
    }

    /// Parse WIF text; `path` only names the file in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self, WifError> {
        let cx = Ctx {
            path,
            sections: split_sections(path, text)?,
        };
        let whole = |msg: &str| WifError {
            path: path.to_path_buf(),
            section: String::new(),
            line: 0,
            message: msg.to_string(),
        };

        let declared_shafts = cx.usize_value("WEAVING", "shafts", MAX_SHAFTS)?;
        let declared_treadles = cx.usize_value("WEAVING", "treadles", MAX_SHAFTS)?;
        let rising_shed = cx.bool_value("WEAVING", "rising shed")?.unwrap_or(true);
        let warp_threads = cx.usize_value("WARP", "threads", MAX_PATTERN_SIDE)?;
        let weft_threads = cx.usize_value("WEFT", "threads", MAX_PATTERN_SIDE)?;

        let shaft_bound = declared_shafts.unwrap_or(MAX_SHAFTS);
        let treadle_bound = declared_treadles.unwrap_or(MAX_SHAFTS);
        let threading = cx.index_lists(
            "THREADING",
            warp_threads.unwrap_or(MAX_PATTERN_SIDE),
            shaft_bound,
            "shaft",
        )?;
        if cx.section("THREADING").is_none() {
            return Err(whole("the file has no [THREADING] section"));
        }
        let has_liftplan = cx.section("LIFTPLAN").is_some();
        let has_treadling = cx.section("TREADLING").is_some() && cx.section("TIEUP").is_some();
        if !has_liftplan && !has_treadling {
            return Err(whole(
                "the file has neither [LIFTPLAN] nor [TREADLING] with [TIEUP]",
            ));
        }
        let pick_bound = weft_threads.unwrap_or(MAX_PATTERN_SIDE);
        let (lift_map, from_liftplan) = if has_liftplan {
            (
                cx.index_lists("LIFTPLAN", pick_bound, shaft_bound, "shaft")?,
                true,
            )
        } else {
            let tieup = cx.index_lists("TIEUP", treadle_bound, shaft_bound, "shaft")?;
            let treadling = cx.index_lists("TREADLING", pick_bound, treadle_bound, "treadle")?;
            let mut lifts = BTreeMap::new();
            for (pick, (treadles, line)) in treadling {
                let mut shafts: Vec<usize> = Vec::new();
                for t in treadles {
                    if let Some((s, _)) = tieup.get(&(t + 1)) {
                        for &sh in s {
                            if !shafts.contains(&sh) {
                                shafts.push(sh);
                            }
                        }
                    }
                }
                lifts.insert(pick, (shafts, line));
            }
            (lifts, false)
        };

        let ends = warp_threads.unwrap_or_else(|| max_index(&threading));
        let picks = weft_threads.unwrap_or_else(|| max_index(&lift_map));
        if ends == 0 {
            return Err(whole("the draft has no warp ends"));
        }
        if picks == 0 {
            return Err(whole("the draft has no picks"));
        }
        let used_shafts = threading
            .values()
            .chain(lift_map.values())
            .flat_map(|(v, _)| v.iter().map(|s| s + 1))
            .max()
            .unwrap_or(0);
        let shafts = declared_shafts.unwrap_or(used_shafts);
        let treadles = if from_liftplan {
            0
        } else {
            declared_treadles.unwrap_or(0)
        };

        let mut thr = vec![Vec::new(); ends];
        for (e, (v, _)) in threading {
            thr[e - 1] = v;
        }
        let mut lifts = vec![Vec::new(); picks];
        for (p, (v, _)) in lift_map {
            lifts[p - 1] = v;
        }

        let (warp_colours, weft_colours) = read_colours(&cx, ends, picks)?;
        Ok(Self {
            shafts,
            treadles,
            rising_shed,
            threading: thr,
            lifts,
            from_liftplan,
            warp_colours,
            weft_colours,
        })
    }

    /// Number of warp ends.
    pub fn ends(&self) -> usize {
        self.threading.len()
    }

    /// Number of picks.
    pub fn picks(&self) -> usize {
        self.lifts.len()
    }

    /// Whether warp end `end` (0-based) is up on pick `pick` (0-based).
    pub fn warp_up(&self, end: usize, pick: usize) -> bool {
        let lifted = self.threading[end]
            .iter()
            .any(|s| self.lifts[pick].contains(s));
        lifted == self.rising_shed
    }

    /// The drawdown in model orientation: row `i` = warp end `i + 1`, column `j` = pick `j + 1`,
    /// 1 = warp up. Sizes were checked while parsing, so this fails only on an internal bug.
    pub fn pattern(&self) -> Result<WeavePattern, PatternError> {
        let n_words = self.shafts.max(1).div_ceil(64);
        let mask = |v: &[usize]| {
            let mut m = vec![0u64; n_words];
            for &s in v {
                if s / 64 < n_words {
                    m[s / 64] |= 1 << (s % 64);
                }
            }
            m
        };
        let thr: Vec<Vec<u64>> = self.threading.iter().map(|v| mask(v)).collect();
        let lift: Vec<Vec<u64>> = self.lifts.iter().map(|v| mask(v)).collect();
        WeavePattern::from_fn(self.picks(), self.ends(), |e, p| {
            let any = thr[e].iter().zip(&lift[p]).any(|(a, b)| a & b != 0);
            any == self.rising_shed
        })
    }
}

/// The palette, then per-thread colours (`[WARP COLORS]` entry, else the `[WARP]` `Color`).
type Colours = Vec<Option<[f32; 3]>>;

fn read_colours(cx: &Ctx<'_>, ends: usize, picks: usize) -> Result<(Colours, Colours), WifError> {
    let (lo, hi) = match cx.value("COLOR PALETTE", "range") {
        None => (0.0, 255.0),
        Some(e) => {
            let parts: Vec<&str> = e.value.split(',').map(str::trim).collect();
            let parsed: Option<Vec<f32>> = parts.iter().map(|p| p.parse::<f32>().ok()).collect();
            match parsed.as_deref() {
                Some([a, b]) if b > a => (*a, *b),
                _ => {
                    return Err(cx.err(
                        "COLOR PALETTE",
                        e.line,
                        format!(
                            "`Range` must be `min,max` with max > min, got `{}`",
                            e.value
                        ),
                    ));
                }
            }
        }
    };
    let to_rgb = |section: &str, e: &Entry, value: &str| -> Result<[f32; 3], WifError> {
        let parts: Vec<&str> = value.split(',').map(str::trim).collect();
        let nums: Option<Vec<f32>> = parts.iter().map(|p| p.parse::<f32>().ok()).collect();
        match nums.as_deref() {
            Some([r, g, b]) => {
                let mut c = [0.0; 3];
                for (k, v) in [r, g, b].into_iter().enumerate() {
                    if *v < lo || *v > hi {
                        return Err(cx.err(
                            section,
                            e.line,
                            format!("colour value {v} is outside the palette range {lo}..{hi}"),
                        ));
                    }
                    c[k] = srgb_to_linear((v - lo) / (hi - lo));
                }
                Ok(c)
            }
            _ => Err(cx.err(
                section,
                e.line,
                format!("a colour must be `r,g,b`, got `{value}`"),
            )),
        }
    };
    let mut table: BTreeMap<usize, [f32; 3]> = BTreeMap::new();
    if let Some(sec) = cx.section("COLOR TABLE") {
        for e in &sec.entries {
            let idx: usize = e.key.parse().map_err(|_| {
                cx.err(
                    "COLOR TABLE",
                    e.line,
                    format!("`{}` is not a colour number", e.key),
                )
            })?;
            table.insert(idx, to_rgb("COLOR TABLE", e, &e.value)?);
        }
    }
    let lookup = |section: &str, e: &Entry| -> Result<[f32; 3], WifError> {
        let v = e.value.trim();
        if v.contains(',') {
            return to_rgb(section, e, v);
        }
        let idx: usize = v
            .parse()
            .map_err(|_| cx.err(section, e.line, format!("`{v}` is not a colour number")))?;
        table.get(&idx).copied().ok_or_else(|| {
            cx.err(
                section,
                e.line,
                format!("colour {idx} is not in [COLOR TABLE]"),
            )
        })
    };
    let per_thread = |family: &str, list: &str, n: usize| -> Result<Colours, WifError> {
        let default = match cx.value(family, "color") {
            Some(e) => Some(lookup(family, e)?),
            None => None,
        };
        let mut out = vec![default; n];
        if let Some(sec) = cx.section(list) {
            for e in &sec.entries {
                let idx: usize = e.key.parse().map_err(|_| {
                    cx.err(list, e.line, format!("`{}` is not a thread number", e.key))
                })?;
                if idx == 0 || idx > n {
                    return Err(cx.err(
                        list,
                        e.line,
                        format!("thread number {idx} is outside 1..={n}"),
                    ));
                }
                out[idx - 1] = Some(lookup(list, e)?);
            }
        }
        Ok(out)
    };
    Ok((
        per_thread("WARP", "WARP COLORS", ends)?,
        per_thread("WEFT", "WEFT COLORS", picks)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weaves::rows;

    fn parse(text: &str) -> Result<Wif, WifError> {
        Wif::parse(Path::new("test.wif"), text)
    }

    #[test]
    fn plain_weave_two_shafts() {
        let w = parse(
            "[WIF]\nVersion=1.1\n[WEAVING]\nShafts=2\nTreadles=2\n[WARP]\nThreads=4\n[WEFT]\nThreads=2\n\
             [THREADING]\n1=1\n2=2\n3=1\n4=2\n[TIEUP]\n1=1\n2=2\n[TREADLING]\n1=1\n2=2\n",
        )
        .unwrap();
        let g = w.pattern().unwrap();
        assert_eq!((g.height(), g.width()), (4, 2));
        assert_eq!(rows(&g), ["10", "01", "10", "01"]);
        assert!(!w.from_liftplan);
    }

    #[test]
    fn case_comments_crlf_and_private_sections() {
        let w = parse(
            "; a comment\r\n[wif]\r\nversion=1.1\r\n[Private Stuff]\r\nno equals sign here\r\n\
             [weaving]\r\nshafts = 2 ; two\r\nRISING SHED=Yes\r\n[threading]\r\n1=2\r\n2=1\r\n\
             [liftplan]\r\n1=1\r\n2=2\r\n[TEXT]\r\nnote=a;b\r\n",
        )
        .unwrap();
        assert_eq!(rows(&w.pattern().unwrap()), ["01", "10"]);
    }

    #[test]
    fn errors_name_file_section_and_line() {
        let e = parse("[WEAVING]\nShafts=2\n[THREADING]\n1=1\n2=3\n[LIFTPLAN]\n1=1\n").unwrap_err();
        assert_eq!((e.section.as_str(), e.line), ("THREADING", 5));
        assert!(
            e.to_string()
                .starts_with("test.wif:5: [THREADING]: shaft 3"),
            "{e}"
        );
        let e = parse("[WEAVING]\nShafts=x\n").unwrap_err();
        assert_eq!((e.section.as_str(), e.line), ("WEAVING", 2));
        let e = parse("[THREADING]\n1=1\n1=2\n[LIFTPLAN]\n1=1\n").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.message.contains("first on line 2"));
        let e = parse("[THREADING]\n1=1\n").unwrap_err();
        assert_eq!(e.line, 0);
        let e = parse("[THREADING]\njunk\n").unwrap_err();
        assert_eq!(e.line, 2);
        let e = parse("[WARP]\nThreads=100000\n").unwrap_err();
        assert!(e.message.contains("maximum"), "{e}");
        let e = parse("[THREADING\n").unwrap_err();
        assert_eq!(e.line, 1);
    }

    #[test]
    fn colours_from_palette_ranges() {
        let w = parse(
            "[COLOR PALETTE]\nEntries=2\nRange=0,999\n[COLOR TABLE]\n1=999,0,0\n2=0,0,999\n\
             [WARP]\nThreads=2\nColor=1\n[WEFT]\nThreads=1\n[WARP COLORS]\n2=2\n\
             [THREADING]\n1=1\n2=1\n[LIFTPLAN]\n1=1\n",
        )
        .unwrap();
        assert_eq!(
            w.warp_colours,
            vec![Some([1.0, 0.0, 0.0]), Some([0.0, 0.0, 1.0])]
        );
        assert_eq!(w.weft_colours, vec![None]);
        let w = parse(
            "[COLOR TABLE]\n1=255,128,0\n[WEFT]\nColor=1\n[THREADING]\n1=1\n[LIFTPLAN]\n1=1\n",
        )
        .unwrap();
        let c = w.weft_colours[0].unwrap();
        assert!((c[1] - srgb_to_linear(128.0 / 255.0)).abs() < 1e-6 && c[0] == 1.0 && c[2] == 0.0);
        let e = parse("[COLOR PALETTE]\nRange=0,255\n[COLOR TABLE]\n1=300,0,0\n[THREADING]\n1=1\n[LIFTPLAN]\n1=1\n")
            .unwrap_err();
        assert_eq!((e.section.as_str(), e.line), ("COLOR TABLE", 4));
        let e = parse("[WARP COLORS]\n1=7\n[THREADING]\n1=1\n[LIFTPLAN]\n1=1\n").unwrap_err();
        assert!(e.message.contains("not in [COLOR TABLE]"), "{e}");
    }
}
