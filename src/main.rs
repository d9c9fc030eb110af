//! The `rsx` binary: parses the command line and hands over to the library.

fn main() {
    std::process::exit(rsx::cli::main_with_args());
}
