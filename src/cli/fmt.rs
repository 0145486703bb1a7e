//! `inbetween fmt`: rewrite scenes in the canonical layout (`syntax::format`), or with `--check` only
//! list the ones that would change, for CI.

use super::args::{Quiet, Scenes};
use super::scene::{
    EXIT_OUTPUT, EXIT_SCENE, EXIT_USAGE, emit_diagnostics, output_failed, plural, say, stdout_failed, usage,
};
use inbetween::diag::{FileId, Sources};
use inbetween::{FileLoader, Loader};
use std::io::{Read, Write};
use std::path::Path;
use std::process::ExitCode;

/// Lay scenes out canonically: indentation, one statement per line, aligned keys, comments kept
#[derive(clap::Args)]
#[command(after_help = "`-` reads a scene on stdin and writes it formatted to stdout.\n\n\
    Exit status: 0 done (with --check: every file is formatted), 1 with --check a file would change, \
    or a scene has syntax errors (it is left as it is), 2 bad usage, an unreadable file or a glob that \
    matches none, \
    3 a file could not be written, 141 the reader of standard output closed it (`| head`; nothing is \
    said).")]
pub struct Args {
    #[command(flatten)]
    scenes: Scenes,
    /// Change nothing: list the files whose layout would change and exit 1 if there are any
    #[arg(long)]
    check: bool,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let scenes = &args.scenes.scenes;
    if scenes.iter().any(|s| s.as_os_str() == "-") {
        if scenes.len() > 1 {
            return usage("`-` (stdin) cannot be mixed with files");
        }
        return stdin(args.check);
    }
    let (mut code, mut tally) = (0, Tally::default());
    for file in args.scenes.files() {
        code = code.max(match file {
            Ok(path) => match one(&path, args.check, &mut tally) {
                Ok(code) => code,
                Err(e) => return ExitCode::from(stdout_failed(&e)),
            },
            Err(no_match) => {
                stderr!("error: {}", no_match.message);
                EXIT_USAGE
            }
        });
    }
    if !args.quiet.quiet {
        tally.say(args.check);
    }
    ExitCode::from(code)
}

/// How many files were already formatted and how many changed (or, with `--check`, would).
#[derive(Default)]
struct Tally {
    same: usize,
    changed: usize,
}

impl Tally {
    /// The line that ends a run, on stderr; none where no file could be formatted (each said why).
    fn say(&self, check: bool) {
        let changed = plural(self.changed, "file");
        match (self.changed, self.same, check) {
            (0, 0, _) => {}
            (0, same, _) => stderr!("{} already formatted", plural(same, "file")),
            (_, same, true) => stderr!("{changed} would be reformatted, {same} already formatted"),
            (_, same, false) => stderr!("reformatted {changed}, {same} already formatted"),
        }
    }
}

/// Formats one file, counted in `tally`; returns its exit status, or `Err` where standard output
/// cannot be written.
fn one(path: &Path, check: bool, tally: &mut Tally) -> std::io::Result<u8> {
    let bytes = match FileLoader.load(path) {
        Ok(t) => t,
        Err(e) => {
            stderr!("error: cannot read `{}`: {e}", path.display());
            return Ok(EXIT_USAGE);
        }
    };
    // A file that is not UTF-8 gets `check`'s diagnostic at its first bad byte; it is left as it is.
    let Ok(text) = String::from_utf8(bytes) else {
        if let Ok(checked) = inbetween::check_file(&FileLoader, path) {
            emit_diagnostics(&checked.sources, &checked.diagnostics, false);
        }
        stderr!("{}: not formatted", path.display());
        return Ok(EXIT_SCENE);
    };
    let formatted = match formatted(&path.display().to_string(), &text) {
        Ok(f) => f,
        Err(()) => return Ok(EXIT_SCENE),
    };
    if formatted == text {
        tally.same += 1;
        return Ok(0);
    }
    if check {
        tally.changed += 1;
        say(format_args!("{}", path.display()))?;
        return Ok(EXIT_SCENE);
    }
    match inbetween::export::write_file(path, formatted.as_bytes(), false) {
        Ok(()) => {
            tally.changed += 1;
            Ok(0)
        }
        Err(e) => {
            output_failed(&e);
            Ok(EXIT_OUTPUT)
        }
    }
}

fn stdin(check: bool) -> ExitCode {
    let mut text = String::new();
    if let Err(e) = std::io::stdin().read_to_string(&mut text) {
        return usage(&format!("cannot read stdin: {e}"));
    }
    match formatted("<stdin>", &text) {
        Err(()) => ExitCode::from(EXIT_SCENE),
        Ok(f) if check => ExitCode::from(if f == text { 0 } else { EXIT_SCENE }),
        Ok(f) => {
            let mut out = std::io::stdout().lock();
            match out.write_all(f.as_bytes()).and_then(|()| out.flush()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => ExitCode::from(stdout_failed(&e)),
            }
        }
    }
}

/// The formatted text, or `Err` after printing the syntax errors that stop formatting.
fn formatted(name: &str, text: &str) -> Result<String, ()> {
    inbetween::syntax::format(FileId(0), text).map_err(|diagnostics| {
        let mut sources = Sources::new();
        sources.add(name, text);
        emit_diagnostics(&sources, &diagnostics, false);
        stderr!("{name}: not formatted, {}", plural(diagnostics.len(), "syntax error"));
    })
}
