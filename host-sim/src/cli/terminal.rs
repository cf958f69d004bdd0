//! What the program writes for its user on stdout and stderr: the report
//! of a run, warnings, and text made safe for a terminal.

use host_sim::output::OutputWarning;
use std::io::Write as _;

/// Writes to stdout; a reader that went away (`host-sim ... | head`) ends
/// the program quietly instead of panicking.
pub(crate) fn emit(args: std::fmt::Arguments) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("host-sim: error: stdout: {e}");
        std::process::exit(2);
    }
}

/// Writes a run's report: to stdout through [`emit`], or to stderr when
/// stdout carries an output (`--trace -`, `replay --out -`).
pub(crate) fn report(on_stderr: bool, text: std::fmt::Arguments) {
    if on_stderr {
        eprint!("{text}");
    } else {
        emit(text);
    }
}

/// Says what went wrong after an output was in place.
pub(crate) fn warn(warning: &OutputWarning) {
    eprintln!("host-sim: warning: {}", escaped(&warning.to_string()));
}

/// `text` with its control characters but line ends and tabs escaped, so
/// an error quoting a file cannot drive the terminal.
pub(crate) fn escaped(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\n' | '\t' => c.to_string(),
            c if c.is_control() => c.escape_debug().to_string(),
            c => c.to_string(),
        })
        .collect()
}
