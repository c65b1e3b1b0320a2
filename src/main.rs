//! The `shapespace` command. Parsing and dispatch only; the work is in the library.
//!
//! Errors reach the user as exactly one line on stderr, `shapespace: <message>`, with the
//! exit code of the [`CliError`](shapespace::cli::CliError) (2 for bad input or usage, as
//! clap uses for usage errors; 1 for a negative answer). No error path panics; should a
//! bug panic anyway, the hook installed here still prints one line (never a backtrace)
//! and the process exits with code 101.

use clap::Parser;

/// Large blocks in transparent huge pages: fewer page faults and TLB misses on the big
/// arrays of an overlay or a factorization (see `shapespace::alloc`).
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn main() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".to_string());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!(
            "shapespace: internal error (a bug, please report it): {}{at}",
            one_line(&payload)
        );
    }));
    let cli = shapespace::cli::Cli::parse();
    if let Err(e) = shapespace::cli::run(&cli) {
        eprintln!("shapespace: {}", one_line(&e.message));
        std::process::exit(e.code);
    }
}

/// The message on one line: any line breaks (e.g. from a nested error) become "; ".
fn one_line(message: &str) -> String {
    message
        .trim_end()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}
