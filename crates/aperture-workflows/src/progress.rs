//! Progress of a long workflow, reported to whoever drives it (a progress bar
//! in the binary, a tqdm bar in Python, nothing in a sweep worker).

/// Receives the progress of a workflow. Every method has a do-nothing
/// default, so a driver implements only what it shows.
pub trait Progress: Sync {
    /// A new stage starts, with `total` steps (0 when unknown).
    fn stage(&self, _message: &str, _total: u64) {}
    /// `steps` more steps of the current stage are done.
    fn advance(&self, _steps: u64) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
