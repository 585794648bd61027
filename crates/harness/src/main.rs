use clap::Parser;

fn main() {
    let cli = harness::cli::Cli::parse();
    if let Err(e) = harness::cli::main_with(cli) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
