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

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

    /// Counts what it is told.
    #[derive(Default)]
    struct Tally {
        total: AtomicU64,
        done: AtomicU64,
        finished: AtomicU64,
    }

    impl Progress for Tally {
        fn start(&self, total: u64) {
            self.total.store(total, Relaxed);
            self.done.store(0, Relaxed);
        }
        fn reach(&self, done: u64) {
            self.done.store(done, Relaxed);
        }
        fn advance(&self, n: u64) {
            self.done.fetch_add(n, Relaxed);
        }
        fn finish(&self) {
            self.finished.fetch_add(1, Relaxed);
        }
    }

    #[test]
    fn inference_tells_a_programs_own_progress_all_of_its_work() {
        use crate::infer::pipeline::{infer_with, Mode};
        use crate::study::synth::{generate, SynthOptions};
        let (rec, _) = generate(&SynthOptions {
            frames: 600,
            ..SynthOptions::default()
        });
        let p = crate::infer::settings::Settings::default()
            .params(&rec)
            .unwrap();
        for mode in [Mode::Exact, Mode::Streaming] {
            let t = Tally::default();
            infer_with(&rec, &p, mode, &t).unwrap();
            let (total, done) = (t.total.load(Relaxed), t.done.load(Relaxed));
            assert!(total > 0 && done >= total, "{mode:?}: {done} of {total}");
            assert_eq!(t.finished.load(Relaxed), 1, "{mode:?}: finished once");
        }
    }
}
