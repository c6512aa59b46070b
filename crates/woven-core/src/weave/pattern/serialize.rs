//! serde (feature `serde`) for [`WeavePattern`], by hand: the pattern is written as its rows.
//!
//! A [`WeavePattern`] is (de)serialised as a map with one key, `rows`: a list
//! of strings of `0`/`1`, one per warp (row `i` = warp `i`, character `j` = weft `j`, `1` = warp
//! over weft; docs/model.md §3.1, paper §4.1). In TOML: `pattern = { rows = ["10", "01"] }`.
//! Deserialisation validates while it reads, so a bad pattern is a deserialiser error that names
//! the 0-based row and column, never a panic: only `0` and `1` (no spaces), all rows as long as
//! row 0, at least one row and one column, and at most [`MAX_SIDE`] rows and columns (checked
//! before the bits are stored). The bits are packed as they arrive (one bit per cell, no
//! per-cell byte buffer) and the pattern is built by [`WeavePattern::from_fn`], which checks
//! the size again and builds the transition counts.
//!

use super::{MAX_SIDE, PatternError, WeavePattern};
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeSeq, SerializeStruct};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The only key of a serialised pattern.
const FIELDS: &[&str] = &["rows"];

/// serde (feature `serde`): a pattern is written as a map with one key, `rows`, a list of
/// strings of `0`/`1`, one per row (row `i` = warp `i`, character `j` = weft `j`, `1` = warp over
/// weft; docs/model.md §3.1). In TOML: `pattern = { rows = ["10", "01"] }`. `Deserialize` reads the
/// same form back.
impl Serialize for WeavePattern {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("WeavePattern", 1)?;
        st.serialize_field("rows", &RowsOut(self))?;
        st.end()
    }
}

/// The `rows` list of a pattern being serialised.
struct RowsOut<'a>(&'a WeavePattern);

impl Serialize for RowsOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let p = self.0;
        let mut seq = s.serialize_seq(Some(p.height()))?;
        let mut row = String::with_capacity(p.width());
        for i in 0..p.height() {
            row.clear();
            row.extend((0..p.width()).map(|j| if p.get(i as i64, j as i64) { '1' } else { '0' }));
            seq.serialize_element(row.as_str())?;
        }
        seq.end()
    }
}

/// serde (feature `serde`): reads the `{ rows = ["0101", ...] }` form written by `Serialize`
/// and validates it while reading, so a bad pattern is a deserialiser error, never a panic: a
/// character other than `0`/`1` (no spaces), a row of a different length from row 0, an empty
/// list or row, or more than [`MAX_SIDE`] rows or columns (refused
/// before the bits are stored) is an error naming the 0-based row (and column). The bits are
/// packed as they arrive and the pattern is built by [`WeavePattern::from_fn`].
impl<'de> Deserialize<'de> for WeavePattern {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("WeavePattern", FIELDS, PatternVisitor)
    }
}

/// The one key of the pattern map.
struct RowsKey;

impl<'de> Deserialize<'de> for RowsKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = RowsKey;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("the key `rows`")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RowsKey, E> {
                if v == "rows" {
                    Ok(RowsKey)
                } else {
                    Err(E::unknown_field(v, FIELDS))
                }
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

struct PatternVisitor;

impl<'de> Visitor<'de> for PatternVisitor {
    type Value = WeavePattern;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a weave pattern `{ rows = [\"0101\", ...] }`")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<WeavePattern, A::Error> {
        let mut pattern = None;
        while let Some(RowsKey) = map.next_key()? {
            if pattern.is_some() {
                return Err(de::Error::duplicate_field("rows"));
            }
            pattern = Some(map.next_value_seed(RowsSeed)?);
        }
        pattern.ok_or_else(|| de::Error::missing_field("rows"))
    }

    /// Sequential formats write a struct as the sequence of its fields: here the one `rows`.
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<WeavePattern, A::Error> {
        seq.next_element_seed(RowsSeed)?
            .ok_or_else(|| de::Error::invalid_length(0, &self))
    }
}

/// Deserialises the `rows` list straight into packed bits.
struct RowsSeed;

impl<'de> DeserializeSeed<'de> for RowsSeed {
    type Value = WeavePattern;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<WeavePattern, D::Error> {
        d.deserialize_seq(RowsVisitor)
    }
}

/// Rows read so far, one bit per cell, `words` 64-bit words per row.
struct Bits {
    width: usize,
    words: usize,
    height: usize,
    bits: Vec<u64>,
}

impl Bits {
    fn get(&self, i: usize, j: usize) -> bool {
        (self.bits[i * self.words + j / 64] >> (j % 64)) & 1 == 1
    }
}

struct RowsVisitor;

impl<'de> Visitor<'de> for RowsVisitor {
    type Value = WeavePattern;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a list of weave pattern rows (strings of 0 and 1)")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<WeavePattern, A::Error> {
        let mut acc = Bits {
            width: 0,
            words: 0,
            height: 0,
            bits: Vec::new(),
        };
        while seq.next_element_seed(RowSeed(&mut acc))?.is_some() {}
        if acc.height == 0 {
            return Err(de::Error::custom(PatternError::Empty));
        }
        WeavePattern::from_fn(acc.width, acc.height, |i, j| acc.get(i, j))
            .map_err(de::Error::custom)
    }
}

/// Deserialises one row string and appends it to the packed bits.
struct RowSeed<'a>(&'a mut Bits);

impl<'de> DeserializeSeed<'de> for RowSeed<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_str(self)
    }
}

impl Visitor<'_> for RowSeed<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "weave pattern row {} as a string of 0 and 1",
            self.0.height
        )
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<(), E> {
        let acc = self.0;
        let row = acc.height;
        if row >= MAX_SIDE {
            return Err(E::custom(PatternError::TooLarge {
                width: acc.width,
                height: row + 1,
                max: MAX_SIDE,
            }));
        }
        // Row 0 fixes the width; its cells are counted before anything is stored.
        if row == 0 {
            let cells = v.chars().count();
            if cells == 0 {
                return Err(E::custom(PatternError::Empty));
            }
            if cells > MAX_SIDE {
                return Err(E::custom(PatternError::TooLarge {
                    width: cells,
                    height: 1,
                    max: MAX_SIDE,
                }));
            }
            acc.width = cells;
            acc.words = cells.div_ceil(64);
        }
        let start = acc.bits.len();
        acc.bits.resize(start + acc.words, 0);
        let mut j = 0usize;
        for ch in v.chars() {
            let bit = match ch {
                '0' => 0u64,
                '1' => 1u64,
                _ => {
                    return Err(E::custom(format_args!(
                        "weave pattern row {row}, column {j} (0-based): unexpected character \
                         {ch:?} (expected '0' or '1')"
                    )));
                }
            };
            if j == acc.width {
                return Err(E::custom(ragged(row, acc.width, v)));
            }
            acc.bits[start + j / 64] |= bit << (j % 64);
            j += 1;
        }
        if j != acc.width {
            return Err(E::custom(ragged(row, acc.width, v)));
        }
        acc.height += 1;
        Ok(())
    }
}

/// The error for a row whose length differs from row 0's (0-based row, as in
/// [`WeavePattern::from_rows`]).
fn ragged(row: usize, expected: usize, v: &str) -> PatternError {
    PatternError::Ragged {
        row,
        expected,
        found: v.chars().count(),
    }
}
