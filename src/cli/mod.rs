//! The `shapespace` command: one file per subcommand, each a thin call into the library.
