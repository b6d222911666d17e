//! The `hisplat` binary: everything is in [`hisplat_host::cli`].

fn main() -> std::process::ExitCode {
    hisplat_host::cli::main()
}
