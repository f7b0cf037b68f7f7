//! `bugnav`: the command-line program (the library's [`bugnav_cli::main_from`]).

fn main() {
    std::process::exit(bugnav_cli::main_from(std::env::args_os()));
}
