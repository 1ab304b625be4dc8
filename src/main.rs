fn main() -> std::process::ExitCode {
    uq::cli::main()
}
