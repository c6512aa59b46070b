//! Weave names for the command line and scene files, and the printed weavability report.
//!
//! The matrices themselves come from `woven_core::WeavePattern`'s generators
//! (docs/model.md §11.2); this module only reads short names such as `twill2/2` or `sateen8`.
//! Orientation (docs/model.md §3.1; paper §4.1): row `i` = warp `i` (runs along U), column `j` = weft `j`,
//! 1 = warp over weft.

use std::fmt;

use woven_core::{Face, PatternError, WeavabilityReport, WeavePattern};

/// The names [`named`] accepts, for help texts.
pub const NAME_FORMS: &str =
    "plain, basketN, twillU/D, twillU/D/M, satinN, satinN/M, sateenN, sateenN/M";

/// Why a weave name was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NameError {
    /// Not one of the forms in [`NAME_FORMS`].
    Unknown(String),
    /// A known form with parameters that make no such weave.
    Illegal(String, PatternError),
}

impl fmt::Display for NameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unknown(n) => write!(f, "unknown weave `{n}` (known forms: {NAME_FORMS})"),
            Self::Illegal(n, e) => write!(f, "weave `{n}`: {e}"),
        }
    }
}

impl std::error::Error for NameError {}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The smallest legal satin move for `n` harnesses (`1 < m < n − 1`, coprime to `n`;
/// docs/model.md §11.2: 5→2, 7→2, 8→3, 9→2, 10→3, 12→5; 6 has none).
pub fn default_satin_move(n: u32) -> Option<u32> {
    (2..n.saturating_sub(1)).find(|&m| gcd(m, n) == 1)
}

/// A weave from a short name: `plain`, `basketN` (default 2), `twillU/D` (move 1) or
/// `twillU/D/M`, `satinN` / `satinN/M` (warp-faced, default 5 with its smallest legal move),
/// `sateenN` / `sateenN/M` (weft-faced). Case-insensitive; spaces, `-` and `_` are ignored.
/// `twill1/3` is the weft-faced twill (the wefts float over three warps).
pub fn named(name: &str) -> Result<WeavePattern, NameError> {
    let clean: String = name
        .chars()
        .filter(|c| !matches!(c, ' ' | '-' | '_'))
        .collect::<String>()
        .to_lowercase();
    let unknown = || NameError::Unknown(name.to_string());
    let illegal = |e| NameError::Illegal(name.to_string(), e);
    let nums = |rest: &str| -> Result<Vec<u32>, NameError> {
        if rest.is_empty() {
            return Ok(Vec::new());
        }
        rest.split('/')
            .map(|p| p.parse::<u32>().map_err(|_| unknown()))
            .collect()
    };
    if clean == "plain" {
        return Ok(WeavePattern::plain());
    }
    if let Some(rest) = clean.strip_prefix("basket") {
        return match nums(rest)?.as_slice() {
            [] => WeavePattern::basket(2).map_err(illegal),
            [n] => WeavePattern::basket(*n as usize).map_err(illegal),
            _ => Err(unknown()),
        };
    }
    if let Some(rest) = clean.strip_prefix("twill") {
        return match nums(rest)?.as_slice() {
            [] => WeavePattern::twill(2, 2, 1, Face::Warp).map_err(illegal),
            [u, d] => WeavePattern::twill(*u, *d, 1, Face::Warp).map_err(illegal),
            [u, d, m] => WeavePattern::twill(*u, *d, *m, Face::Warp).map_err(illegal),
            _ => Err(unknown()),
        };
    }
    for (prefix, face) in [("satin", Face::Warp), ("sateen", Face::Weft)] {
        if let Some(rest) = clean.strip_prefix(prefix) {
            let (n, m) = match nums(rest)?.as_slice() {
                [] => (5, 2),
                // No legal move (n < 5 or n = 6): let the generator name the reason.
                [n] => (*n, default_satin_move(*n).unwrap_or(2)),
                [n, m] => (*n, *m),
                _ => return Err(unknown()),
            };
            return WeavePattern::satin(n, m, face).map_err(illegal);
        }
    }
    Err(unknown())
}

/// The weavability report as printed by `woven pattern` and `woven validate`.
pub fn report(p: &WeavePattern, r: &WeavabilityReport) -> String {
    let list = |v: &[usize]| {
        let mut s: Vec<String> = v.iter().take(8).map(|i| i.to_string()).collect();
        if v.len() > 8 {
            s.push(format!("... ({} in all)", v.len()));
        }
        s.join(", ")
    };
    let mut out = format!(
        "pattern: {} warps (rows) x {} wefts (columns)\n",
        p.height(),
        p.width()
    );
    if r.is_weavable() {
        out.push_str("weavable: every warp and every weft interlaces\n");
    } else {
        out.push_str("NOT weavable: some yarns never interlace and would fall out of the cloth\n");
        if !r.rows_without_interlacing.is_empty() {
            out.push_str(&format!(
                "  warps (rows) without interlacing: {}\n",
                list(&r.rows_without_interlacing)
            ));
        }
        if !r.cols_without_interlacing.is_empty() {
            out.push_str(&format!(
                "  wefts (columns) without interlacing: {}\n",
                list(&r.cols_without_interlacing)
            ));
        }
    }
    out.push_str(&format!(
        "longest float along a warp (row): {} cells\nlongest float along a weft (column): {} cells",
        r.longest_float_row, r.longest_float_col
    ));
    out
}

/// Rows of a pattern as `0`/`1` strings (row `i` = warp `i`).
pub fn rows(p: &WeavePattern) -> Vec<String> {
    (0..p.height() as i64)
        .map(|i| {
            (0..p.width() as i64)
                .map(|j| if p.get(i, j) { '1' } else { '0' })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(name: &str) -> String {
        rows(&named(name).unwrap()).join(" ")
    }

    #[test]
    fn names_give_the_matrices_of_model_section_11() {
        assert_eq!(r("plain"), "10 01");
        assert_eq!(r("basket"), "1100 1100 0011 0011");
        assert_eq!(r("Basket-2"), "1100 1100 0011 0011");
        assert_eq!(r("twill2/1"), "110 011 101");
        assert_eq!(r("twill 3/1"), "1110 0111 1011 1101");
        assert_eq!(r("twill2/2"), "1100 0110 0011 1001");
        assert_eq!(r("satin5"), "01111 11011 11110 10111 11101");
        assert_eq!(r("satin"), "01111 11011 11110 10111 11101");
        assert_eq!(
            r("satin_8"),
            "01111111 11101111 11111101 10111111 11110111 11111110 11011111 11111011"
        );
        assert_eq!(r("sateen5"), "10000 00100 00001 01000 00010");
        // The generator's weft-faced twill: the wefts float over three warps per row.
        assert_eq!(r("twill1/3"), "1000 0100 0010 0001");
    }

    #[test]
    fn default_moves_follow_the_legal_table() {
        let got: Vec<Option<u32>> = [5, 6, 7, 8, 9, 10, 12, 14]
            .iter()
            .map(|&n| default_satin_move(n))
            .collect();
        assert_eq!(
            got,
            [
                Some(2),
                None,
                Some(2),
                Some(3),
                Some(2),
                Some(3),
                Some(5),
                Some(3)
            ]
        );
    }

    #[test]
    fn bad_names_are_refused_with_the_reason() {
        assert!(matches!(named("satin6"), Err(NameError::Illegal(..))));
        assert!(matches!(named("satin8/2"), Err(NameError::Illegal(..))));
        assert!(matches!(named("twill0/2"), Err(NameError::Illegal(..))));
        assert!(matches!(named("houndstooth"), Err(NameError::Unknown(_))));
        assert!(matches!(named("twillx/2"), Err(NameError::Unknown(_))));
        assert!(matches!(named("twill1/2/3/4"), Err(NameError::Unknown(_))));
        let e = named("satin4").unwrap_err().to_string();
        assert!(e.contains("satin4") && e.contains("5 harnesses"), "{e}");
    }

    #[test]
    fn report_names_loose_yarns() {
        let p = WeavePattern::parse("1111\n0101\n0110\n").unwrap();
        let s = report(&p, &p.weavability());
        assert!(s.contains("NOT weavable"), "{s}");
        assert!(s.contains("warps (rows) without interlacing: 0"), "{s}");
        assert!(s.contains("wefts (columns) without interlacing: 1"), "{s}");
        let p = named("twill2/2").unwrap();
        assert!(report(&p, &p.weavability()).contains("weavable: every warp"));
    }
}
