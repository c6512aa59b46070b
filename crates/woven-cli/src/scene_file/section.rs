//! Reading one section of the scene file: the kind it names, the keys that apply to it,
//! deserialisation that keeps toml's spans, and errors that name the key.
//!
//! A section's table holds the keys of a common part `C` (keys every kind has) and, in a
//! section with kinds, the keys of the Desc types of the kind its `kind` key names
//! ([`Kinds`], made with [`declare_kinds!`]). Every part is a plain serde struct with
//! `deny_unknown_fields`; the table is split between the parts by their [`keys`] (serde's
//! `flatten` would lose the spans), so the keys a kind accepts are exactly the fields of its
//! types. A key outside them is refused: as not applying when another kind has it, else as
//! unknown, with the nearest key of the kind suggested.

use std::ops::Range;

use serde::de::DeserializeOwned;
use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

use super::keys;
use crate::diag::{Diagnostic, Diagnostics, SourceFile, nearest, quote_list, suggest};

/// A section as written: the keys every kind has, and the kind with its own keys.
#[derive(Clone, Debug)]
pub struct Section<C, K> {
    /// The keys of every kind.
    pub common: C,
    /// The kind (`kind = "..."`) with its own keys.
    pub kind: K,
    /// Where each key of the table is written, for errors found after reading.
    pub spans: KeySpans,
}

/// The byte span of every key of a section's table and of its nested tables, by dotted path
/// (`warp.eta`): where an error found after reading points (a value out of its range, say).
#[derive(Clone, Debug, Default)]
pub struct KeySpans(Vec<(String, Range<usize>)>);

impl KeySpans {
    /// The spans of `table`'s keys and, below them, of every nested table's.
    fn of(table: &DeTable<'_>) -> KeySpans {
        fn walk(table: &DeTable<'_>, prefix: &str, out: &mut Vec<(String, Range<usize>)>) {
            for (k, v) in table.iter() {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                if let Some(t) = v.get_ref().as_table() {
                    walk(t, &path, out);
                }
                out.push((path, v.span()));
            }
        }
        let mut out = Vec::new();
        walk(table, "", &mut out);
        KeySpans(out)
    }

    /// The span of the value of key `path` (dotted), if the table has it.
    pub fn get(&self, path: &str) -> Option<Range<usize>> {
        self.0
            .iter()
            .find(|(k, _)| k == path)
            .map(|(_, s)| s.clone())
    }
}

impl<C: DeserializeOwned, K: Kinds> Section<C, K> {
    /// The section's entry in the key reference.
    pub(super) const TABLE: KindTable = KindTable {
        section: K::SECTION,
        kinds: K::NAMES,
        keys: Self::keys,
    };

    /// The keys a section of kind `kind` accepts besides `kind` (the kind's, then the common
    /// ones); `None` for an unknown kind.
    pub fn keys(kind: &str) -> Option<Vec<&'static str>> {
        let mut k = K::keys(kind)?;
        k.extend_from_slice(keys::<C>());
        Some(k)
    }
}

/// Declares `*Desc` structs: each derives `Deserialize` (and `Clone`, `Debug`, `Default`) and
/// denies unknown fields, so every table of the scene file refuses a key its type lacks.
macro_rules! descs {
    ($($(#[$doc:meta])* pub struct $name:ident { $($body:tt)* })+) => {
        $(
            $(#[$doc])*
            #[derive(Clone, Debug, Default, serde::Deserialize)]
            #[serde(deny_unknown_fields)]
            pub struct $name { $($body)* }
        )+
    };
}
pub(crate) use descs;

descs! {
    /// The common part of a section whose kinds share no key.
    pub struct NoKeys {}
}

/// A section with kinds, as the key reference lists it.
#[derive(Clone, Copy)]
pub(super) struct KindTable {
    /// The section's name.
    pub section: &'static str,
    /// Its kinds.
    pub kinds: &'static [&'static str],
    /// The keys of one kind ([`Section::keys`]).
    pub keys: fn(&str) -> Option<Vec<&'static str>>,
}

/// A key the scene format no longer has: refused by name, with the reason.
#[derive(Clone, Copy, Debug)]
pub struct RemovedKey {
    /// The key.
    pub key: &'static str,
    /// Why it went (completes "`key` is no longer a scene key: ...").
    pub why: &'static str,
}

/// The kinds of a section, each read into its own Desc types. Made by [`declare_kinds!`].
pub trait Kinds: Sized {
    /// The section's name in messages (`shape`).
    const SECTION: &'static str;
    /// The kind of a table without `kind`; `None` when `kind` is required.
    const DEFAULT: Option<&'static str>;
    /// Every kind, in the order the scene-format reference lists them.
    const NAMES: &'static [&'static str];
    /// The keys of kind `kind` (its Desc types' fields); `None` for an unknown kind.
    fn keys(kind: &str) -> Option<Vec<&'static str>>;
    /// Read kind `kind` from a section's table (each Desc type takes its own keys).
    fn read(kind: &str, table: &Spanned<DeValue<'_>>) -> Result<Self, toml::de::Error>;
}

/// Declares a section's kinds: an enum with one variant per kind, holding that kind's Desc
/// types (one or more, each taking its own keys of the table), and its [`Kinds`] impl.
macro_rules! declare_kinds {
    (
        $(#[$doc:meta])*
        pub enum $name:ident in $section:literal, default $default:expr;
        $($(#[$vdoc:meta])* $variant:ident($($part:ty),+) = $kind:literal,)+
    ) => {
        $(#[$doc])*
        #[derive(Clone, Debug)]
        #[allow(
            clippy::large_enum_variant,
            reason = "read once per section of a scene file; boxing would only add indirection"
        )]
        pub enum $name {
            $($(#[$vdoc])* $variant($($part),+),)+
        }

        impl $crate::scene_file::Kinds for $name {
            const SECTION: &'static str = $section;
            const DEFAULT: Option<&'static str> = $default;
            const NAMES: &'static [&'static str] = &[$($kind),+];

            fn keys(kind: &str) -> Option<Vec<&'static str>> {
                match kind {
                    $($kind => Some([$($crate::scene_file::keys::<$part>()),+].concat()),)+
                    _ => None,
                }
            }

            fn read(
                kind: &str,
                table: &toml::Spanned<toml::de::DeValue<'_>>,
            ) -> Result<Self, toml::de::Error> {
                use $crate::scene_file::section::part;
                match kind {
                    $($kind => Ok(Self::$variant($(part::<$part>(table)?),+)),)+
                    _ => Err(<toml::de::Error as serde::de::Error>::custom(format!(
                        "unknown {} kind `{kind}`",
                        $section
                    ))),
                }
            }
        }
    };
}
pub(crate) use declare_kinds;

/// Deserialise `T` from the keys of `table` that are `T`'s fields (spans kept).
pub fn part<T: DeserializeOwned>(table: &Spanned<DeValue<'_>>) -> Result<T, toml::de::Error> {
    let fields = keys::<T>();
    let mut own = DeTable::new();
    if let Some(t) = table.get_ref().as_table() {
        for (k, v) in t.iter() {
            if fields.contains(&k.get_ref().as_ref()) {
                own.insert(k.clone(), v.clone());
            }
        }
    }
    T::deserialize(ValueDeserializer::from(Spanned::new(
        table.span(),
        DeValue::Table(own),
    )))
}

/// Read a section without kinds: its keys are `T`'s; `removed` keys are refused by name.
pub(super) fn read_plain<T: DeserializeOwned>(
    src: &SourceFile,
    value: &Spanned<DeValue<'_>>,
    prefix: &str,
    removed: &[RemovedKey],
    diags: &mut Diagnostics,
) -> Option<Spanned<T>> {
    let table = as_table(src, value, prefix, diags)?;
    let own = keys::<T>();
    let checked = KeyCheck {
        src,
        prefix,
        own: Some(own),
        every: own,
        removed,
        kind: None,
    }
    .check(table, diags);
    match part::<T>(value) {
        Ok(v) => checked.then(|| Spanned::new(value.span(), v)),
        Err(e) => {
            diags.push(section_error(src, &e, table, prefix, value.span()));
            None
        }
    }
}

/// Read a section with kinds `K` and common keys `C`.
pub(super) fn read_section<C: DeserializeOwned, K: Kinds>(
    src: &SourceFile,
    value: &Spanned<DeValue<'_>>,
    prefix: &str,
    diags: &mut Diagnostics,
) -> Option<Spanned<Section<C, K>>> {
    let table = as_table(src, value, prefix, diags)?;
    let kind = kind_of::<K>(src, value, table, prefix, diags);
    let own = kind.as_deref().and_then(Section::<C, K>::keys);
    let mut every = keys::<C>().to_vec();
    for k in K::NAMES.iter().filter_map(|k| K::keys(k)).flatten() {
        if !every.contains(&k) {
            every.push(k);
        }
    }
    let checked = KeyCheck {
        src,
        prefix,
        own: own.as_deref(),
        every: &every,
        removed: &[],
        kind: Some((K::SECTION, kind.as_deref().unwrap_or(""))),
    }
    .check(table, diags);
    let kind = kind?;
    let read = part::<C>(value).and_then(|common| {
        K::read(&kind, value).map(|kind| Section {
            common,
            kind,
            spans: KeySpans::of(table),
        })
    });
    match read {
        Ok(v) => checked.then(|| Spanned::new(value.span(), v)),
        Err(e) => {
            diags.push(section_error(src, &e, table, prefix, value.span()));
            None
        }
    }
}

/// The table of a section value, or a diagnostic.
fn as_table<'v, 'i>(
    src: &SourceFile,
    value: &'v Spanned<DeValue<'i>>,
    prefix: &str,
    diags: &mut Diagnostics,
) -> Option<&'v DeTable<'i>> {
    let table = value.get_ref().as_table();
    if table.is_none() {
        diags.push(src.at(
            value.span(),
            prefix,
            format!(
                "`{prefix}` must be a table, found {}",
                value.get_ref().type_str()
            ),
        ));
    }
    table
}

/// The kind a section's table names (or the section's default); `None`, with a diagnostic,
/// when it names none or an unknown one.
fn kind_of<K: Kinds>(
    src: &SourceFile,
    value: &Spanned<DeValue<'_>>,
    table: &DeTable<'_>,
    prefix: &str,
    diags: &mut Diagnostics,
) -> Option<String> {
    let Some(k) = table.get("kind") else {
        if K::DEFAULT.is_none() {
            diags.push(
                src.at(value.span(), prefix, format!("`{prefix}` has no `kind`"))
                    .with_help(format!("one of {}", quote_list(K::NAMES))),
            );
        }
        return K::DEFAULT.map(str::to_string);
    };
    let Some(kind) = k.get_ref().as_str() else {
        diags.push(src.at(
            k.span(),
            format!("{prefix}.kind"),
            "`kind` must be a string",
        ));
        return None;
    };
    if K::NAMES.contains(&kind) {
        return Some(kind.to_string());
    }
    let help = match nearest(kind, K::NAMES.iter().copied()) {
        Some(c) => format!("did you mean `{c}`?"),
        None => format!("one of {}", quote_list(K::NAMES)),
    };
    diags.push(
        src.at(
            k.span(),
            format!("{prefix}.kind"),
            format!("unknown {} kind `{kind}`", K::SECTION),
        )
        .with_help(help),
    );
    None
}

/// Which keys a section's table may hold.
struct KeyCheck<'a> {
    src: &'a SourceFile,
    prefix: &'a str,
    /// The keys of the table's kind (all keys of a section without kinds); `None` when the
    /// kind is not known.
    own: Option<&'a [&'static str]>,
    /// The keys of every kind of the section.
    every: &'a [&'static str],
    /// Keys the format no longer has.
    removed: &'a [RemovedKey],
    /// Section name and kind, in a section with kinds.
    kind: Option<(&'a str, &'a str)>,
}

impl KeyCheck<'_> {
    /// Report every key of `table` outside its kind's keys; whether the section can be used
    /// (a removed key is reported but does not stop the others from being read).
    fn check(&self, table: &DeTable<'_>, diags: &mut Diagnostics) -> bool {
        let mut ok = true;
        for (k, v) in table.iter() {
            let name = k.get_ref().as_ref();
            let key = format!("{}.{name}", self.prefix);
            if (self.kind.is_some() && name == "kind")
                || self.own.unwrap_or(self.every).contains(&name)
            {
                continue;
            }
            if let Some(r) = self.removed.iter().find(|r| r.key == name) {
                diags.push(
                    self.src
                        .at(
                            v.span(),
                            key,
                            format!("`{name}` is no longer a scene key: {}", r.why),
                        )
                        .with_help("delete this line"),
                );
                continue;
            }
            ok = false;
            match (self.kind, self.own) {
                (Some((section, kind)), Some(own)) if self.every.contains(&name) => diags.push(
                    self.src
                        .at(
                            k.span(),
                            key,
                            format!("`{name}` does not apply to a {section} of kind `{kind}`"),
                        )
                        .with_help(format!("keys of `{kind}`: {}", quote_list(own))),
                ),
                _ => {
                    let mut candidates = self.own.unwrap_or(self.every).to_vec();
                    if self.kind.is_some() {
                        candidates.push("kind");
                    }
                    diags.push(
                        self.src
                            .at(k.span(), key, format!("unknown key `{name}`"))
                            .with_help(suggest(name, &candidates)),
                    );
                }
            }
        }
        ok
    }
}

/// Dotted path of the innermost key whose key or value contains byte `pos`.
fn key_at(table: &DeTable<'_>, pos: usize, prefix: &str) -> Option<String> {
    for (k, v) in table.iter() {
        let name = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        let ks = k.span();
        let vs = v.span();
        if ks.contains(&pos) {
            return Some(name);
        }
        // A table written under its own header (`[material.m.warp]`) has a value span that
        // need not cover its keys, so nested tables are searched whatever their span.
        if let Some(t) = v.get_ref().as_table()
            && let Some(inner) = key_at(t, pos, &name)
        {
            return Some(inner);
        }
        if vs.contains(&pos) || vs.start == pos {
            return Some(name);
        }
    }
    None
}

/// Turn a toml/serde error inside one section into a diagnostic with key path and suggestion.
fn section_error(
    src: &SourceFile,
    e: &toml::de::Error,
    table: &DeTable<'_>,
    prefix: &str,
    fallback: Range<usize>,
) -> Diagnostic {
    let span = e.span().unwrap_or(fallback);
    let key = key_at(table, span.start, prefix).unwrap_or_else(|| prefix.to_string());
    let msg = e.message();
    // serde's "unknown field `x`, expected one of `a`, `b`" and "unknown variant ...": the
    // name, and the nearest of the names it lists.
    for (prefix, what) in [("unknown field `", "key"), ("unknown variant `", "value")] {
        if let Some(rest) = msg.strip_prefix(prefix) {
            let (name, rest) = rest.split_once('`').unwrap_or((rest, ""));
            let candidates: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
            let mut d = src.at(span, key, format!("unknown {what} `{name}`"));
            d.help = Some(suggest(name, &candidates));
            return d;
        }
    }
    src.at(span, key, msg.replace("invalid type: ", "wrong type: "))
}
