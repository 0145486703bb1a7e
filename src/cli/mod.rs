//! The `inbetween` command line: one file per command, the arguments they share in `args`, and the
//! load → diagnostics → exit code sequence in `scene`.

/// `eprintln!` that never panics: where standard error cannot be written (`2>&1 | head`, closed by
/// its reader) the message is lost, not the process. Every message of the command line goes through it.
macro_rules! stderr {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod args;
mod check;
mod completions;
mod eval;
mod fmt;
mod lsp;
mod motion;
mod new;
mod onion;
mod preview;
mod render;
mod scene;
mod serve;
mod sheet;
mod verify;
mod watch;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "inbetween",
    version,
    about = "Headless key-frame film renderer: dope sheet in, PNG sequence out",
    long_about = "Headless key-frame film renderer after Burtnyk & Wein (1976).\n\n\
        Write a dope sheet (a `.dope` text file: film header, drawings, cels of key frames, camera), then \
        `inbetween check` it and `inbetween render` it to a PNG sequence. The language is described in README.md.",
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 frames could not be written, \
        141 the reader of standard output closed it (`| head`; nothing is said).\n\n\
        Examples:\n  inbetween check scenes/bouncing_ball.dope\n  \
        inbetween render scenes/bouncing_ball.dope -o out/ball_####.png\n  \
        inbetween render scenes/bouncing_ball.dope -o out/ball_%04d.png --frames 10..20 -j 2"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The commands that read a scene (a path: `motion export` is a subcommand), which alone take
/// `--allow-path`.
const READ_SCENES: [&[&str]; 10] = [
    &["render"],
    &["verify"],
    &["eval"],
    &["onion"],
    &["preview"],
    &["sheet"],
    &["watch"],
    &["check"],
    &["lsp"],
    &["motion", "export"],
];

/// The command line: the derived commands, with `--allow-path` on those that read a scene (what
/// `--help`, the man pages and the completions show).
pub fn command() -> clap::Command {
    fn allow_path(command: clap::Command, path: &[&str]) -> clap::Command {
        match path {
            [] => command.arg(
                clap::Arg::new("allow_path")
                    .long("allow-path")
                    .value_name("DIR")
                    .action(clap::ArgAction::Append)
                    .value_parser(clap::value_parser!(std::path::PathBuf))
                    .help(
                        "Let the scene's `include` and `from` paths reach files in DIR too (repeatable; \
                        a project says it once in `inbetween.project`); by default a scene reads only files \
                        in its own folder and below",
                    ),
            ),
            [first, rest @ ..] => command.mut_subcommand(*first, |sub| allow_path(sub, rest)),
        }
    }
    READ_SCENES
        .iter()
        .fold(Cli::command(), |command, path| allow_path(command, path))
}

/// Parses the arguments and runs the command.
pub fn main() -> ExitCode {
    let matches = command().get_matches();
    let mut allowed = Vec::new();
    let mut level = &matches;
    while let Some((_, sub)) = level.subcommand() {
        if let Ok(Some(dirs)) = sub.try_get_many::<std::path::PathBuf>("allow_path") {
            allowed.extend(dirs.cloned());
        }
        level = sub;
    }
    match Cli::from_arg_matches(&matches) {
        Ok(cli) => {
            scene::allow_paths(allowed);
            cli.run()
        }
        Err(e) => e.exit(),
    }
}

#[derive(Subcommand)]
enum Command {
    Render(render::Args),
    Verify(verify::Args),
    Eval(eval::Args),
    Onion(onion::Args),
    Preview(preview::Args),
    Sheet(sheet::Args),
    Watch(watch::Args),
    Serve(serve::Args),
    Check(check::Args),
    Fmt(fmt::Args),
    Lsp(lsp::Args),
    Completions(completions::CompletionsArgs),
    Man(completions::ManArgs),
    New(new::Args),
    Motion(motion::Args),
}

impl Cli {
    /// Runs the command.
    pub fn run(self) -> ExitCode {
        match self.command {
            Command::Render(a) => render::run(a),
            Command::Verify(a) => verify::run(a),
            Command::Eval(a) => eval::run(a),
            Command::Onion(a) => onion::run(a),
            Command::Preview(a) => preview::run(a),
            Command::Sheet(a) => sheet::run(a),
            Command::Watch(a) => watch::run(a),
            Command::Serve(a) => serve::run(a),
            Command::Check(a) => check::run(a),
            Command::Fmt(a) => fmt::run(a),
            Command::Lsp(a) => lsp::run(a),
            Command::Completions(a) => completions::completions(a),
            Command::Man(a) => completions::man(a),
            Command::New(a) => new::run(a),
            Command::Motion(a) => motion::run(a),
        }
    }
}
