//! `inbetween check`: parse and validate scenes without rendering, for people (codespan-rendered
//! diagnostics, as every command prints them) or tools (`--message-format json`, one object a line).

use super::args::expand;
use super::scene::{EXIT_SCENE, EXIT_USAGE, load_status, plural, usage};
use inbetween::export::{FileStatus, diagnostic_json, file_json, summary_json};
use inbetween::{FileLoader, diag};
use std::path::Path;
use std::process::ExitCode;

/// Parse and validate scenes without rendering; prints every diagnostic
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 every scene is valid (warnings allowed), 1 a scene has errors, \
    2 bad usage or an unreadable file.\n\n\
    With --message-format json, stdout has one JSON object per line: a `diagnostic` for each \
    diagnostic, a `file` after each file's diagnostics and a `summary` last (schema in README.md)."
)]
pub struct Args {
    /// The scene files (.dope); globs like `scenes/*.dope` are expanded
    #[arg(required = true, value_name = "SCENE")]
    scenes: Vec<String>,
    /// `human` (rendered, on stderr) or `json` (one object per line, on stdout)
    #[arg(long, value_name = "FORMAT", value_enum, default_value_t = MessageFormat::Human)]
    message_format: MessageFormat,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MessageFormat {
    Human,
    Json,
}

pub fn run(args: Args) -> ExitCode {
    let paths = match expand(&args.scenes) {
        Ok(p) => p,
        Err(e) => return usage(&e),
    };
    let codes: Vec<u8> = match args.message_format {
        MessageFormat::Human => paths.iter().map(|p| human(p)).collect(),
        MessageFormat::Json => json(&paths),
    };
    // The worst outcome decides: usage (an unreadable file) over scene errors over success.
    let code = if codes.contains(&EXIT_USAGE) {
        EXIT_USAGE
    } else {
        codes.into_iter().max().unwrap_or(0)
    };
    ExitCode::from(code)
}

/// One file for people: its diagnostics on stderr, then `ok — …` on stdout or the error count.
fn human(path: &Path) -> u8 {
    let sheet = match load_status(path, false, "") {
        Ok(scene) => scene.sheet,
        Err(code) => return code,
    };
    let f = &sheet.film;
    println!(
        "{}: ok — \"{}\", {} x {} px, {} frames at {} fps, {}",
        path.display(),
        f.title,
        f.width,
        f.height,
        f.frames,
        f.rate,
        plural(sheet.cels.len(), "cel")
    );
    0
}

/// Every file for tools, on stdout; returns each file's exit code.
fn json(paths: &[std::path::PathBuf]) -> Vec<u8> {
    let (mut ok, mut errors, mut warnings) = (0, 0, 0);
    let mut codes = Vec::new();
    for path in paths {
        let name = path.display().to_string();
        let checked = match inbetween::check_file_allowing(&FileLoader, path, super::scene::allowed()) {
            Ok(c) => c,
            Err(message) => {
                println!("{}", file_json(&name, FileStatus::Unreadable, 0, 0, Some(&message)));
                codes.push(EXIT_USAGE);
                continue;
            }
        };
        for d in &checked.diagnostics {
            println!("{}", diagnostic_json(&checked.sources, d));
        }
        let e = diag::error_count(&checked.diagnostics);
        let w = checked.diagnostics.len() - e;
        let status = if e == 0 { FileStatus::Ok } else { FileStatus::Errors };
        println!("{}", file_json(&name, status, e, w, None));
        ok += usize::from(e == 0);
        errors += e;
        warnings += w;
        codes.push(if e == 0 { 0 } else { EXIT_SCENE });
    }
    println!("{}", summary_json(paths.len(), ok, errors, warnings));
    codes
}
