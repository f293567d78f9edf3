//! A render program in its own process: its `progress <fraction> <message>` lines relayed to
//! a progress bar, its other stdout passed through, its stderr kept for the one line that says
//! what went wrong. Blender's render and Mitsuba's share it.

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};

use strata_core::progress::Progress;

use crate::RenderError;

/// Runs `cmd` to the end under a progress bar named `label`. On failure the error is the
/// program's own `<error_prefix>` line (without the prefix), else its last line; on success
/// its stderr, for the caller to pick lines from.
pub(crate) fn run(cmd: &mut Command, label: &str, error_prefix: &str) -> Result<String, RenderError> {
    let program = cmd.get_program().to_string_lossy().into_owned();
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| RenderError::Failed(format!("cannot start {program}: {e}")))?;
    // Drain stderr on its own thread so a chatty renderer cannot block on a full pipe.
    let mut stderr = child.stderr.take().expect("piped");
    let errors = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let progress = Progress::new(label, 1000);
    for line in BufReader::new(child.stdout.take().expect("piped")).lines().map_while(Result::ok) {
        match parse_progress(&line) {
            Some((fraction, message)) => {
                progress.set(fraction, message);
            }
            None => println!("{line}"),
        }
    }
    progress.finish();
    let status = child.wait().map_err(|e| RenderError::Failed(e.to_string()))?;
    let errors = errors.join().unwrap_or_default();
    if !status.success() {
        return Err(RenderError::Failed(error_line(&errors, error_prefix)));
    }
    Ok(errors)
}

/// `progress 0.25 rendering` -> (0.25, "rendering").
fn parse_progress(line: &str) -> Option<(f64, &str)> {
    let rest = line.strip_prefix("progress ")?;
    let (fraction, message) = rest.split_once(' ').unwrap_or((rest, ""));
    fraction.parse::<f64>().ok().filter(|f| (0.0..=1.0).contains(f)).map(|f| (f, message))
}

/// The last line of `stderr` that starts with `prefix`, without it, else the last line.
pub(crate) fn error_line(stderr: &str, prefix: &str) -> String {
    let lines: Vec<&str> = stderr.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let chosen = lines.iter().rev().find(|l| l.starts_with(prefix)).or(lines.last());
    chosen.map_or("the render process exited with an error and said nothing".to_owned(), |l| {
        l.trim_start_matches(prefix).trim().to_owned()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_lines_parse() {
        assert_eq!(parse_progress("progress 0.5 rendering sample 4/8"), Some((0.5, "rendering sample 4/8")));
        assert_eq!(parse_progress("progress 1"), Some((1.0, "")));
        assert_eq!(parse_progress("progress 1.5 no"), None);
        assert_eq!(parse_progress("Fra:1 Mem:12M"), None);
    }

    #[test]
    fn failure_prefers_the_programs_own_error_line() {
        let text = "Read blend\nrender: error: scene.usda: no camera\nwarning: something\n";
        assert_eq!(error_line(text, "render: error:"), "scene.usda: no camera");
        assert_eq!(error_line("a\nlast words\n", "render: error:"), "last words");
        assert!(error_line("", "render: error:").contains("said nothing"));
        assert_eq!(error_line("mitsuba: error: no camera\n", "mitsuba: error:"), "no camera");
    }
}
