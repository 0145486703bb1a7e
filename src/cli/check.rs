//! `inbetween check`: parse and validate scenes without rendering, for people (codespan-rendered
//! diagnostics, as every command prints them) or tools (`--message-format json`, one object a line).

use super::args::{NoMatch, Scenes};
use super::scene::{EXIT_SCENE, EXIT_USAGE, load_status, plural, say, stdout_failed};
use inbetween::export::{FileStatus, diagnostic_json, file_json, summary_json};
use inbetween::{FileLoader, diag};
use std::path::PathBuf;
use std::process::ExitCode;

/// Parse and validate scenes without rendering; prints every diagnostic
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 every scene is valid (warnings allowed), 1 a scene has errors, \
    2 bad usage, an unreadable file or a glob that matches none, 3 standard output could not be \
    written, 141 the reader of standard output closed it (`| head`; nothing is said).\n\n\
    With --message-format json, stdout has one JSON object per line: a `diagnostic` for each \
    diagnostic, a `file` after each file's diagnostics and a `summary` last (schema in README.md)."
)]
pub struct Args {
    #[command(flatten)]
    scenes: Scenes,
    /// `human` (rendered, on stderr) or `json` (one object per line, on stdout)
    #[arg(long, value_name = "FORMAT", value_enum, default_value_t = MessageFormat::Human)]
    message_format: MessageFormat,
    /// For people: print nothing but errors (no warnings, no `ok` lines); JSON is always complete
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MessageFormat {
    Human,
    Json,
}

pub fn run(args: Args) -> ExitCode {
    let files = args.scenes.files();
    let codes = match args.message_format {
        MessageFormat::Human => files.iter().map(|file| human(file, args.quiet)).collect(),
        MessageFormat::Json => json(&files),
    };
    let codes: Vec<u8> = match codes {
        Ok(codes) => codes,
        Err(e) => return ExitCode::from(stdout_failed(&e)),
    };
    // The worst outcome decides: usage (an unreadable file) over scene errors over success.
    let code = if codes.contains(&EXIT_USAGE) {
        EXIT_USAGE
    } else {
        codes.into_iter().max().unwrap_or(0)
    };
    ExitCode::from(code)
}

/// One file for people: its diagnostics on stderr (only errors when `quiet`), then `ok — …` on stdout
/// (not when `quiet`) or the error count; `Err` where standard output cannot be written.
fn human(file: &Result<PathBuf, NoMatch>, quiet: bool) -> std::io::Result<u8> {
    let path = match file {
        Ok(path) => path,
        Err(no_match) => {
            stderr!("error: {}", no_match.message);
            return Ok(EXIT_USAGE);
        }
    };
    let sheet = match load_status(path, quiet, "") {
        Ok(scene) => scene.sheet,
        Err(code) => return Ok(code),
    };
    if quiet {
        return Ok(0);
    }
    let f = &sheet.film;
    say(format_args!(
        "{}: ok — \"{}\", {} x {} px, {} at {} fps, {}",
        path.display(),
        f.title,
        f.width,
        f.height,
        plural(f.frames as usize, "frame"),
        f.rate,
        plural(sheet.cels.len(), "cel")
    ))?;
    Ok(0)
}

/// Every file for tools, on stdout (a glob that matches none is a file that cannot be read); returns
/// each file's exit code, or `Err` where standard output cannot be written.
fn json(files: &[Result<PathBuf, NoMatch>]) -> std::io::Result<Vec<u8>> {
    let (mut ok, mut errors, mut warnings) = (0, 0, 0);
    let mut codes = Vec::new();
    for file in files {
        let (name, checked) = match file {
            Ok(path) => (
                path.display().to_string(),
                inbetween::check_file_allowing(&FileLoader, path, super::scene::allowed()),
            ),
            Err(no_match) => (no_match.pattern.clone(), Err(no_match.message.clone())),
        };
        let checked = match checked {
            Ok(c) => c,
            Err(message) => {
                let unreadable = file_json(&name, FileStatus::Unreadable, 0, 0, Some(&message));
                say(format_args!("{unreadable}"))?;
                codes.push(EXIT_USAGE);
                continue;
            }
        };
        for d in &checked.diagnostics {
            say(format_args!("{}", diagnostic_json(&checked.sources, d)))?;
        }
        let e = diag::error_count(&checked.diagnostics);
        let w = checked.diagnostics.len() - e;
        let status = if e == 0 { FileStatus::Ok } else { FileStatus::Errors };
        say(format_args!("{}", file_json(&name, status, e, w, None)))?;
        ok += usize::from(e == 0);
        errors += e;
        warnings += w;
        codes.push(if e == 0 { 0 } else { EXIT_SCENE });
    }
    say(format_args!("{}", summary_json(files.len(), ok, errors, warnings)))?;
    Ok(codes)
}
