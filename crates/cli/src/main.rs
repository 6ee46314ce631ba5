//! The `whitted` binary (its code is the `whitted_cli` library beside it).

fn main() -> std::process::ExitCode {
    whitted_cli::main()
}
