//! The `famsim` binary: [`famsim::cli::main`].

fn main() -> std::process::ExitCode {
    famsim::cli::main()
}
