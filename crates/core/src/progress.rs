//! Progress bars that appear only for work that lasts: a bar is drawn once its task has run
//! for a second, so quick stages stay silent and long ones show where they are.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

const SHOW_AFTER: Duration = Duration::from_secs(1);

#[derive(Clone)]
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: Arc<AtomicBool>,
}

impl Progress {
    pub fn new(label: &str, total: u64) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{prefix:>10} [{bar:30}] {percent:>3}% {elapsed} {msg}")
                .expect("static template is valid")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_owned());
        Progress { bar, started: Instant::now(), shown: Arc::new(AtomicBool::new(false)) }
    }

    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
        if self.started.elapsed() > SHOW_AFTER && !self.shown.swap(true, Ordering::Relaxed) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Sets the position as a fraction of the total, with a message (for work that reports
    /// its own progress, such as Blender's render).
    pub fn set(&self, fraction: f64, message: &str) {
        let total = self.bar.length().unwrap_or(1) as f64;
        self.bar.set_position((fraction.clamp(0.0, 1.0) * total) as u64);
        self.bar.set_message(message.to_owned());
        self.inc(0);
    }

    /// A spinner with elapsed time for work that reports no counts (a whole stage); it
    /// appears only if the work is still going after a second.
    pub fn spinner(label: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{prefix:>10} {spinner} {elapsed} {msg}").expect("static template is valid"),
        );
        bar.set_prefix(label.to_owned());
        let progress = Progress { bar, started: Instant::now(), shown: Arc::new(AtomicBool::new(false)) };
        let (bar, shown) = (progress.bar.clone(), progress.shown.clone());
        std::thread::spawn(move || {
            std::thread::sleep(SHOW_AFTER);
            if !bar.is_finished() && !shown.swap(true, Ordering::Relaxed) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                bar.enable_steady_tick(Duration::from_millis(120));
            }
        });
        progress
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
