//! The weldmap binary: parse the arguments, dispatch to a command, print the one-line error.
//! The library does the work; see docs/ARCHITECTURE.md.

mod cli;

use clap::Parser;
use cli::args::{Cli, Command};
use std::process::ExitCode;
use weldmap::error::panic_message;
use weldmap::Error;

fn main() -> ExitCode {
    // panics are caught per face and reported as one line; the default hook would print more
    std::panic::set_hook(Box::new(|_| {}));
    let args = Cli::parse();
    let res = std::panic::catch_unwind(move || match args.command {
        Command::Inspect { file, size, solid } => cli::inspect::run(&file, size, solid),
        Command::Mesh(a) => cli::mesh::run(&a),
        Command::Batch(a) => cli::batch::run(&a),
        Command::Sweep(a) => cli::sweep::run(&a),
    })
    .unwrap_or_else(|p| {
        Err(Error::Internal {
            face: "weldmap".into(),
            what: panic_message(p.as_ref()),
        })
    });
    match res {
        Ok(code) => code,
        Err(e) => {
            eprintln!("weldmap: {}", cli::message(&e));
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
