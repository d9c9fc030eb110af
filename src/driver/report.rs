//! Writing diagnostics to a run's error sink (no colour when the sinks say
//! so). A diagnostic that cannot be written has nowhere else to go.

use crate::diag::{self, Diagnostic};
use crate::sink::Sinks;
use crate::source::SourceMap;

/// Renders `diags` against `sources` to `sinks.err` and flushes it.
pub fn report(sources: &SourceMap, diags: &[Diagnostic], sinks: &mut Sinks) {
    let _ = diag::render_all(sources, diags, sinks.color, &mut sinks.err);
    let _ = sinks.err.flush();
}

use std::io::Write as _;
