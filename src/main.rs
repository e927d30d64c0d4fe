//! The `toonface` binary: see `toonface --help`.

fn main() -> std::process::ExitCode {
    toonface::cli::main()
}
