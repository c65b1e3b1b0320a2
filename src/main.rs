//! The `shapespace` command. Parsing and dispatch only; the work is in the library.

use clap::Parser;

fn main() {
    let cli = shapespace::cli::Cli::parse();
    if let Err(e) = shapespace::cli::run(&cli) {
        eprintln!("shapespace: {}", e.message);
        std::process::exit(e.code);
    }
}
