//! `bumpsurf`: the command line of [`bumpsurf::cli`], as a standalone binary.
fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(bumpsurf::cli::run(std::env::args_os()) as u8)
}
