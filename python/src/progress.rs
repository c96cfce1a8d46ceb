//! Progress bars on stderr, only when the caller asks (`progress=True`):
//! none by default, so notebooks stay quiet.

use aperture_workflows::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// An indicatif bar as the workflows' [`Progress`], hidden unless shown.
pub struct Bar(ProgressBar);

impl Bar {
    /// A visible bar when `show`, a hidden one otherwise.
    pub fn new(show: bool) -> Self {
        let pb = if show {
            ProgressBar::new(1)
        } else {
            ProgressBar::hidden()
        };
        pb.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Bar(pb)
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Progress for Bar {
    fn stage(&self, message: &str, total: u64) {
        self.0.set_message(message.to_string());
        if total > 0 {
            self.0.set_length(total);
            self.0.set_position(0);
        }
    }
    fn advance(&self, steps: u64) {
        self.0.inc(steps);
    }
}
