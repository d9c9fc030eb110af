//! The integration tests, as one test binary (one link instead of one per file).

mod cargo_metadata;
mod cli;
mod closed_pipe;
mod cycles;
mod debug_dap;
mod debug_term;
mod deep_values;
mod docs_examples;
mod fmt;
mod fmt_props;
mod fuzz_seeds;
mod golden;
mod grammar;
mod hostile;
mod interrupt_waits;
mod layering;
mod lsp;
#[cfg(feature = "mqtt")]
mod mqtt;
#[cfg(feature = "mqtt")]
mod mqtt_faults;
#[cfg(feature = "mqtt")]
#[allow(dead_code)]
mod mqtt_support;
mod nesting;
mod net_faults;
mod net_hub;
mod net_hub_error;
mod net_identity;
mod net_process;
mod net_rules;
mod net_scenario;
mod nexus_fidelity;
mod nexus_interop;
mod nexus_replay;
mod nexus_server;
#[allow(dead_code)]
mod nexus_support;
mod nexus_wire;
mod no_panic;
mod qlearn_interrupt;
mod rascal_mode;
mod rascal_observed;
mod readme_features;
mod repl_flags;
mod repl_piped;
#[cfg(unix)]
mod repl_pty;
mod rooms_example;
mod roundtrip;
mod scenario_many;
#[cfg(unix)]
mod status_pty;
mod stop_text;
#[cfg(feature = "viewer")]
mod viewer;
mod vocabulary;
mod vscode_grammar;
