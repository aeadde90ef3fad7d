//! The `bifur` binary: parse, run, report. Bad input exits with code 2, a numerical
//! failure with code 1; either way the message is one line on stderr.

use bifur::cli::{Cli, InputError, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    // Output into a closed pipe (`bifur critical --json | head -3`) ends the process
    // quietly, as it does any Unix tool, instead of a panic on the failed print (Rust
    // starts with SIGPIPE ignored).
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default, before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::from_env() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line: clap's message with what it lists (missing arguments, possible
            // values), without the usage block after it.
            let rendered = e.render().to_string();
            let message: Vec<&str> = rendered
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty())
                .collect();
            let line = if message.is_empty() {
                "invalid arguments".to_string()
            } else {
                message.join(" ")
            };
            eprintln!("{line} (see bifur --help)");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
