//! How long work reports its progress: the library counts, the binary draws.
//!
//! Runs take a [`Progress`] and call it as they go; `gaitlab` draws bars from the
//! calls (indicatif), a test or a quiet run passes [`Quiet`].

/// What a long run reports as it goes.
pub trait Progress: Sync {
    /// A stage begins: `total` units of `unit` (environment steps, trials).
    fn stage(&self, what: &str, total: u64, unit: &str);
    /// `n` more units of the current stage are done.
    fn inc(&self, n: u64);
    /// The current stage is over.
    fn finish(&self);
    /// A line worth telling a person (what is being built where).
    fn note(&self, line: &str);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quiet;

impl Progress for Quiet {
    fn stage(&self, _what: &str, _total: u64, _unit: &str) {}
    fn inc(&self, _n: u64) {}
    fn finish(&self) {}
    fn note(&self, _line: &str) {}
}

/// Runs side by side under one stage: forwards what they count and say, and leaves
/// the stage, begun and ended by their caller, alone.
pub struct Shared<'a>(pub &'a dyn Progress);

impl Progress for Shared<'_> {
    fn stage(&self, _what: &str, _total: u64, _unit: &str) {}
    fn inc(&self, n: u64) {
        self.0.inc(n)
    }
    fn finish(&self) {}
    fn note(&self, line: &str) {
        self.0.note(line)
    }
}
