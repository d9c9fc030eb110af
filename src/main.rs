//! The `rsx` binary: parses the command line and hands over to the library.

/// Counts the heap in use, so that `--max-memory` can refuse an allocation
/// before it is made (see `rsx::limits`).
#[global_allocator]
static ALLOC: rsx::limits::CountingAlloc = rsx::limits::CountingAlloc;

fn main() {
    std::process::exit(rsx::cli::main_with_args());
}
