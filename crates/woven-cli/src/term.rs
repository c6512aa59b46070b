//! The terminal side: standard output and error that never panic, and the signals.
//!
//! - [`say!`](crate::say) writes a line to stdout. A closed pipe (`woven validate s.toml |
//!   head -1`) stops further output quietly; any other failure (`> /dev/full`) is reported once
//!   on stderr when the command ends, with exit code 2. [`note!`](crate::note) writes to stderr
//!   and ignores failures.
//! - SIGINT and SIGTERM: during `woven render` the first one asks the renderer to finish the
//!   tiles in flight; the image rendered so far is written and the command exits with
//!   128 + the signal number (130, 143). A second one, or one outside a render, removes this
//!   process's temporary files and exits at once with that status, touching no output.

use std::fmt;
use std::io::{self, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// Set by the first SIGINT/SIGTERM during a render: the renderer finishes its current tiles.
pub static CANCEL: AtomicBool = AtomicBool::new(false);
/// The first signal received during a render (0 = none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// Whether a render is under way (the first signal then stops it gently).
static RENDERING: AtomicBool = AtomicBool::new(false);
/// The first failure writing stdout.
static STDOUT_FAILURE: Mutex<Option<io::Error>> = Mutex::new(None);

/// Write one line to stdout (see the module docs); use [`say!`](crate::say).
pub fn out(args: fmt::Arguments<'_>) {
    let mut failure = STDOUT_FAILURE.lock().unwrap_or_else(|e| e.into_inner());
    if failure.is_some() {
        return;
    }
    let mut o = io::stdout().lock();
    let r = o
        .write_fmt(args)
        .and_then(|()| o.write_all(b"\n"))
        .and_then(|()| o.flush());
    if let Err(e) = r {
        *failure = Some(e);
    }
}

/// Write one line to stderr, ignoring failures; use [`note!`](crate::note).
pub fn err(args: fmt::Arguments<'_>) {
    let mut e = io::stderr().lock();
    let _ = e.write_fmt(args).and_then(|()| e.write_all(b"\n"));
}

/// A line on stdout that never panics.
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => { $crate::term::out(format_args!($($t)*)) };
}

/// A line on stderr that never panics.
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => { $crate::term::err(format_args!($($t)*)) };
}

/// How writing stdout failed, unless it was a closed pipe (which is not an error).
pub fn stdout_error() -> Option<String> {
    let failure = STDOUT_FAILURE.lock().unwrap_or_else(|e| e.into_inner());
    failure
        .as_ref()
        .filter(|e| e.kind() != io::ErrorKind::BrokenPipe)
        .map(|e| e.to_string())
}

/// Handle SIGINT and SIGTERM as the module docs say (once per process; later calls do
/// nothing).
pub fn install_signal_handlers() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            return;
        };
        std::thread::spawn(move || {
            for sig in signals.forever() {
                if RENDERING.load(Ordering::SeqCst)
                    && SIGNAL
                        .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
                        .is_ok()
                {
                    CANCEL.store(true, Ordering::SeqCst);
                    crate::note!(
                        "{}: finishing the tiles in flight, then writing the image \
                         (send it again to quit at once without writing)",
                        signal_name(sig)
                    );
                } else {
                    crate::outputs::remove_temporaries();
                    std::process::exit(128 + sig);
                }
            }
        });
    });
}

/// Mark the start of a render: from now until [`end_render`], the first signal stops it
/// gently.
pub fn begin_render() {
    CANCEL.store(false, Ordering::SeqCst);
    SIGNAL.store(0, Ordering::SeqCst);
    RENDERING.store(true, Ordering::SeqCst);
}

/// The render is over (its output is written); a signal now exits at once.
pub fn end_render() {
    RENDERING.store(false, Ordering::SeqCst);
}

/// The signal that stopped the render, if one did.
pub fn interrupted_by() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// `SIGINT` / `SIGTERM` / the number.
pub fn signal_name(sig: i32) -> String {
    match sig {
        signal_hook::consts::SIGINT => "SIGINT".into(),
        signal_hook::consts::SIGTERM => "SIGTERM".into(),
        n => format!("signal {n}"),
    }
}
