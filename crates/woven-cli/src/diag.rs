//! Diagnostics that point into a file: `path:line:column: key: message` plus an optional hint.
//!
//! Every user-facing problem with a scene, pattern or WIF file becomes a [`Diagnostic`]; a
//! [`Diagnostics`] collects all of them so `woven validate` can report every problem at once.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A text file held in memory, for turning byte offsets into line and column numbers.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as the user gave it (or as resolved relative to the scene file).
    pub path: PathBuf,
    /// The whole file.
    pub text: String,
}

impl SourceFile {
    /// A source from a path and its contents.
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            text: text.into(),
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        line_col(&self.text, offset)
    }

    /// A diagnostic at a byte span of this file.
    pub fn at(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Diagnostic {
        let (line, column) = self.line_col(span.start);
        Diagnostic {
            path: self.path.clone(),
            line,
            column,
            key: key.into(),
            message: message.into(),
            help: None,
            snippet: self.snippet(span),
        }
    }

    /// The source line containing `span.start`, with a caret marker under the span.
    fn snippet(&self, span: Range<usize>) -> Option<String> {
        let start = span.start.min(self.text.len());
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[start..]
            .find('\n')
            .map_or(self.text.len(), |i| start + i);
        let line = self.text[line_start..line_end].trim_end_matches('\r');
        if line.trim().is_empty() {
            return None;
        }
        let col = self.text[line_start..start].chars().count();
        let end = span.end.clamp(start, line_end);
        let width = self.text[start..end].chars().count().max(1);
        Some(format!("{line}\n{}{}", " ".repeat(col), "^".repeat(width)))
    }
}

/// 1-based line and column (in characters) of a byte offset into `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// One problem in a user file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file the problem is in.
    pub path: PathBuf,
    /// 1-based line (0 when the problem concerns the whole file).
    pub line: usize,
    /// 1-based column (0 when unknown).
    pub column: usize,
    /// Dotted key path (`render.spp`, `shape[2].path`), or the section name for non-TOML files.
    pub key: String,
    /// What is wrong, including the offending value and the bound where there is one.
    pub message: String,
    /// An optional hint: the nearest valid key, the accepted range, ...
    pub help: Option<String>,
    /// The source line with a caret marker, when known.
    pub snippet: Option<String>,
}

impl Diagnostic {
    /// A problem with a whole file (no line known), e.g. a missing file.
    pub fn file(
        path: impl AsRef<Path>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self {
            path: path.as_ref().to_path_buf(),
            line: 0,
            column: 0,
            key: key.into(),
            message: message.into(),
            help: None,
            snippet: None,
        }
    }

    /// Attach a hint.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)?;
        } else {
            write!(f, ": `{}`: {}", self.key, self.message)?;
        }
        if let Some(snippet) = &self.snippet {
            for l in snippet.lines() {
                write!(f, "\n    | {l}")?;
            }
        }
        if let Some(help) = &self.help {
            write!(f, "\n    = help: {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}

/// Every problem found in one pass over the input; an error when non-empty.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// Record one problem.
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Number of problems.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Sort by file, line and column, dropping exact duplicates.
    pub fn sort(&mut self) {
        self.0.sort_by(|a, b| {
            (&a.path, a.line, a.column, &a.key).cmp(&(&b.path, b.line, b.column, &b.key))
        });
        self.0.dedup();
    }

    /// `Ok(())` when empty, else `Err(self)`.
    pub fn into_result(mut self) -> Result<(), Diagnostics> {
        if self.is_empty() {
            Ok(())
        } else {
            self.sort();
            Err(self)
        }
    }
}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Self {
        Self(vec![d])
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "error: {d}")?;
        }
        if self.0.len() > 1 {
            write!(f, "\n{} problems", self.0.len())?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

/// Levenshtein distance between two short strings (case-insensitive).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.to_lowercase().chars().collect();
    let b: Vec<char> = b.to_lowercase().chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate nearest to `word` by edit distance, if it is plausibly a typo of it (distance at
/// most a third of the longer word, at least 1; or one contains the other).
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        let d = edit_distance(word, c);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    let (d, c) = best?;
    let limit = (word.chars().count().max(c.chars().count()) / 3).max(1);
    let contains = word.len() >= 3 && (c.contains(word) || word.contains(c));
    (d <= limit || contains).then_some(c)
}

/// A hint naming the nearest valid key, or listing them all when none is near.
pub fn suggest(word: &str, candidates: &[&str]) -> String {
    match nearest(word, candidates.iter().copied()) {
        Some(c) => format!("did you mean `{c}`?"),
        None => format!("valid keys: {}", quote_list(candidates)),
    }
}

/// `` `a`, `b`, `c` ``.
pub fn quote_list(items: &[&str]) -> String {
    items
        .iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_characters() {
        let t = "a = 1\nbé = 2\n\nc";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 6), (2, 1));
        // 'é' is two bytes: offset of '=' on line 2 is 6 + 3 + 1.
        assert_eq!(line_col(t, 10), (2, 4));
        assert_eq!(line_col(t, t.len() - 1), (4, 1));
        assert_eq!(line_col(t, 10_000), (4, 2));
    }

    #[test]
    fn edit_distance_is_levenshtein() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("spp", "spp"), 0);
        assert_eq!(edit_distance("SPP", "spp"), 0);
        assert_eq!(edit_distance("resolutoin", "resolution"), 2);
    }

    #[test]
    fn nearest_finds_typos_and_refuses_unrelated_words() {
        let keys = ["resolution", "spp", "time", "max_depth", "seed"];
        assert_eq!(nearest("resolutoin", keys), Some("resolution"));
        assert_eq!(nearest("sp", keys), Some("spp"));
        assert_eq!(nearest("maxdepth", keys), Some("max_depth"));
        assert_eq!(nearest("colour", keys), None);
    }

    #[test]
    fn display_names_file_line_column_and_key() {
        let src = SourceFile::new("scene.toml", "[render]\nspq = 4\n");
        let d = src
            .at(9..12, "render.spq", "unknown key")
            .with_help("did you mean `spp`?");
        let s = d.to_string();
        assert!(
            s.starts_with("scene.toml:2:1: `render.spq`: unknown key"),
            "{s}"
        );
        assert!(s.contains("spq = 4\n    | ^^^"), "{s}");
        assert!(s.contains("did you mean `spp`?"), "{s}");
    }
}
