//! `d3po-train`: the command line of [`d3po_train::cli`] (the library holds
//! it, so the Python package runs the same code).

fn main() -> std::process::ExitCode {
    d3po_train::cli::main(std::env::args_os())
}
