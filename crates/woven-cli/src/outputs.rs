//! Every file a command writes, decided in one place before any work starts.
//!
//! [`plan`] turns the output paths of a command into [`Output`]s, or refuses them with one
//! message each:
//! - the extension must be the format written (`.exr`, `.png`, `.obj`);
//! - the path must name a regular file or a new name in an existing directory (never a
//!   directory, FIFO, device or socket: the final rename would replace it);
//! - it must not be one of the command's inputs ([`InputFile`]), compared as canonical paths;
//! - two outputs of one command must be distinct files;
//! - the directory must be writable: the temporary file is created right away, so a permission
//!   problem is found before rendering.
//!
//! [`Output::commit`] writes into the temporary file (its name is unique: `.<name>.<pid>.<n>.tmp`
//! beside the target), `fsync`s it, renames it over the target and `fsync`s the directory, so a
//! finished file survives a kill or a power loss and readers never see half a file. A temporary
//! that is not committed is removed when its `Output` is dropped, and [`remove_temporaries`]
//! removes every live one (the second Ctrl-C or SIGTERM calls it before exiting).

use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Context, Result};

use crate::user_error::UserError;

/// A file format a command writes; the output's extension must be one of its extensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// OpenEXR (`.exr`).
    Exr,
    /// PNG (`.png`).
    Png,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Radiance HDR (`.hdr`).
    Hdr,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Exr => "exr",
            Format::Png => "png",
            Format::Obj => "obj",
            Format::Hdr => "hdr",
        }
    }

    fn name(self) -> &'static str {
        match self {
            Format::Exr => "OpenEXR",
            Format::Png => "PNG",
            Format::Obj => "OBJ",
            Format::Hdr => "Radiance HDR",
        }
    }
}

/// A file a command reads, and where it was named (for the error when an output would replace
/// it): `the scene file`, `s.toml:4:8 (shape[0].path)`.
#[derive(Clone, Debug, PartialEq)]
pub struct InputFile {
    /// The path as resolved (relative to the current directory or absolute).
    pub path: PathBuf,
    /// Where it was named.
    pub named_at: String,
}

/// One requested output: the option that named it (`-o`, `--png`), the path and its format.
#[derive(Clone, Debug)]
pub struct Request<'a> {
    /// The option or key that named the path, for messages.
    pub flag: &'a str,
    /// The path.
    pub path: PathBuf,
    /// The format that will be written.
    pub format: Format,
}

/// Temporaries not yet committed or removed (for [`remove_temporaries`]).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Remove every temporary file of this process that is still there (used on a hard exit).
pub fn remove_temporaries() {
    let live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    for p in live.iter() {
        let _ = fs::remove_file(p);
    }
}

fn unregister(tmp: &Path) {
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    live.retain(|p| p != tmp);
}

/// An output file that passed every check and holds its reserved temporary file.
#[derive(Debug)]
pub struct Output {
    path: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl Output {
    /// The target path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write to a different final name in the same directory (`a.exr` → `a.partial.exr`);
    /// the temporary stays where it is.
    pub fn rename_target(&mut self, path: PathBuf) {
        self.path = path;
    }

    /// Write the file: `write` fills the temporary path, which is then synced and renamed over
    /// the target, and the directory is synced.
    pub fn commit(mut self, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        write(&self.tmp)?;
        let f = File::open(&self.tmp)
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        f.sync_all()
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        drop(f);
        fs::rename(&self.tmp, &self.path).with_context(|| {
            format!(
                "cannot rename {} to {}",
                self.tmp.display(),
                self.path.display()
            )
        })?;
        self.committed = true;
        unregister(&self.tmp);
        // The directory entry: without this the rename may be lost on a power failure.
        if let Ok(d) = File::open(dir_of(&self.path)) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
            unregister(&self.tmp);
        }
    }
}

fn dir_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The canonical form of a path that may not exist yet: its directory canonicalised, then the
/// file name (`./a/../s.toml` and `s.toml` are the same).
pub fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(c) = fs::canonicalize(path) {
        return Some(c);
    }
    let name = path.file_name()?;
    Some(fs::canonicalize(dir_of(path)).ok()?.join(name))
}

/// The name an image rendered before its first full pass is written to: `a.exr` →
/// `a.partial.exr`.
pub fn partial_name(path: &Path) -> PathBuf {
    let stem = path.file_stem().unwrap_or_default();
    let mut name = OsString::from(stem);
    name.push(".partial");
    if let Some(e) = path.extension() {
        name.push(".");
        name.push(e);
    }
    path.with_file_name(name)
}

fn refuse(msg: String) -> anyhow::Error {
    UserError(msg).into()
}

/// Check every requested output against the formats, the file system, the inputs and each
/// other, and reserve a temporary file beside each; see the module docs.
pub fn plan(requests: &[Request<'_>], inputs: &[InputFile]) -> Result<Vec<Output>> {
    let canon_inputs: Vec<(PathBuf, &InputFile)> = inputs
        .iter()
        .filter_map(|i| Some((canonical(&i.path)?, i)))
        .collect();
    let mut canon_outputs: Vec<(PathBuf, &Request<'_>)> = Vec::new();
    for r in requests {
        let p = &r.path;
        let shown = p.display();
        let ext = p
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        if ext != r.format.extension() {
            return Err(refuse(format!(
                "{} {shown}: this output is written as {}; name it with the extension .{}",
                r.flag,
                r.format.name(),
                r.format.extension()
            )));
        }
        let dir = dir_of(p);
        if !dir.is_dir() {
            return Err(refuse(format!(
                "{} {shown}: the directory {} does not exist",
                r.flag,
                dir.display()
            )));
        }
        if let Ok(m) = fs::metadata(p)
            && !m.is_file()
        {
            let what = file_kind(&m);
            return Err(refuse(format!(
                "{} {shown}: is {what}; an output must be a regular file or a new name",
                r.flag
            )));
        }
        let Some(c) = canonical(p) else {
            return Err(refuse(format!(
                "{} {shown}: cannot resolve the path",
                r.flag
            )));
        };
        if let Some((_, i)) = canon_inputs.iter().find(|(ci, _)| *ci == c) {
            return Err(refuse(format!(
                "{} {shown}: is an input of this command ({}); choose another output name",
                r.flag, i.named_at
            )));
        }
        if let Some((_, o)) = canon_outputs.iter().find(|(co, _)| *co == c) {
            return Err(refuse(format!(
                "{} {shown}: is also the {} output; the two outputs must be different files",
                r.flag, o.flag
            )));
        }
        canon_outputs.push((c, r));
    }
    let mut outs = Vec::with_capacity(requests.len());
    for r in requests {
        outs.push(reserve(r)?);
    }
    Ok(outs)
}

fn file_kind(m: &fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = m.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_block_device() || t.is_char_device() {
        "a device"
    } else {
        "not a regular file"
    }
}

/// Create the unique temporary file beside `r.path` (the writability check).
fn reserve(r: &Request<'_>) -> Result<Output> {
    let p = &r.path;
    let mut name = OsString::from(".");
    name.push(p.file_name().unwrap_or_default());
    name.push(format!(
        ".{}.{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = p.with_file_name(name);
    // Registered first, so a hard exit between creation and registration leaves nothing.
    LIVE.lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(tmp.clone());
    match OpenOptions::new().write(true).create_new(true).open(&tmp) {
        Ok(_) => Ok(Output {
            path: p.clone(),
            tmp,
            committed: false,
        }),
        Err(e) => {
            unregister(&tmp);
            Err(refuse(format!(
                "{} {}: cannot write in {}: {e}",
                r.flag,
                p.display(),
                dir_of(p).display()
            )))
        }
    }
}

/// Write one file atomically outside a command's plan (no input list): the same checks on the
/// path, then [`Output::commit`].
pub fn write_atomically(
    path: &Path,
    format: Format,
    write: impl FnOnce(&Path) -> Result<()>,
) -> Result<()> {
    let req = Request {
        flag: "output",
        path: path.to_path_buf(),
        format,
    };
    let mut outs = plan(&[req], &[])?;
    outs.remove(0).commit(write)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("woven-outputs-{name}-{}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn req(path: PathBuf, format: Format) -> Request<'static> {
        Request {
            flag: "-o",
            path,
            format,
        }
    }

    #[test]
    fn partial_names() {
        assert_eq!(
            partial_name(Path::new("a/b.exr")),
            PathBuf::from("a/b.partial.exr")
        );
        assert_eq!(partial_name(Path::new("b")), PathBuf::from("b.partial"));
    }

    #[test]
    fn inputs_are_compared_canonically_and_temporaries_are_unique_and_removed() {
        let d = dir("canon");
        fs::create_dir_all(d.join("a")).unwrap();
        fs::write(d.join("s.exr"), "scene").unwrap();
        let input = InputFile {
            path: d.join("s.exr"),
            named_at: "the scene file".into(),
        };
        let err = plan(
            &[req(d.join("a/../s.exr"), Format::Exr)],
            std::slice::from_ref(&input),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("is an input of this command (the scene file)"),
            "{err}"
        );
        let a = plan(&[req(d.join("x.exr"), Format::Exr)], &[]).unwrap();
        let b = plan(&[req(d.join("x.exr"), Format::Exr)], &[]).unwrap();
        assert_ne!(a[0].tmp, b[0].tmp);
        let tmps = [a[0].tmp.clone(), b[0].tmp.clone()];
        assert!(tmps.iter().all(|t| t.is_file()));
        drop((a, b));
        assert!(tmps.iter().all(|t| !t.exists()));
        assert_eq!(fs::read(d.join("s.exr")).unwrap(), b"scene");
    }

    #[test]
    fn commit_replaces_the_target_and_leaves_no_temporary() {
        let d = dir("commit");
        let p = d.join("o.png");
        fs::write(&p, "old").unwrap();
        write_atomically(&p, Format::Png, |t| Ok(fs::write(t, "new")?)).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        let left: Vec<_> = fs::read_dir(&d).unwrap().collect();
        assert_eq!(left.len(), 1);
        let err = write_atomically(&d.join("o.jpg"), Format::Png, |_| Ok(()))
            .unwrap_err()
            .to_string();
        assert!(err.contains("extension .png"), "{err}");
    }
}
