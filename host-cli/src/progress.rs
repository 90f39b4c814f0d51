//! How long work tells its progress, without the library drawing anything: the `fbm` binary
//! implements [`Progress`] with a terminal progress bar, a program passes its own (or
//! [`QUIET`]). Calls may come from several threads at once (the exact ranges run on all
//! cores), so an implementation is `Sync` and takes `&self`.

/// Receives the progress of one piece of work, in units the work chooses (frames, bytes,
/// pair-frames).
pub trait Progress: Sync {
    /// The work has `total` units.
    fn start(&self, total: u64) {
        let _ = total;
    }
    /// `done` units are done (an absolute position).
    fn reach(&self, done: u64) {
        let _ = done;
    }
    /// `n` more units are done.
    fn advance(&self, n: u64) {
        let _ = n;
    }
    /// The work is over (it is told once, also on an error).
    fn finish(&self) {}
}

/// Progress that nobody watches.
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

impl Progress for Quiet {}

/// The [`Quiet`] progress, for calls that take `&dyn Progress`.
pub const QUIET: &Quiet = &Quiet;
