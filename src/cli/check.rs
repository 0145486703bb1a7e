//! `inbetween check`: parse and validate scenes without rendering, for people (codespan-rendered
//! diagnostics, as every command prints them) or tools (`--message-format json`, one object a line).
//! A file without a `film` header is a fragment (a set that scenes `include`, a motion file): it is
//! checked on its own and said to be included by the scenes of the same run that read it.

use super::args::{Deny, NoMatch, Scenes};
use super::scene::{
    EXIT_SCENE, EXIT_USAGE, allowed, denies_warnings, deny_warnings, judge, plural, say, stdout_failed,
};
use inbetween::export::{FileStatus, diagnostic_json, file_json, fragment_json, summary_json};
use inbetween::{Checked, FileLoader, diag};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Parse and validate scenes without rendering; prints every diagnostic
#[derive(clap::Args)]
#[command(
    after_help = "Exit status: 0 every scene is valid (warnings allowed), 1 a scene has errors (or \
    warnings, with --deny-warnings), 2 bad usage, an unreadable file or a glob that matches none, 3 \
    standard output could not be written, 141 the reader of standard output closed it (`| head`; \
    nothing is said).\n\n\
    A file without a `film` header is a fragment (a set that scenes `include`, a motion file): it is \
    checked on its own (the names it uses defined in it) and said to be included by the scenes of the \
    same run that read it, so `inbetween check 'scenes/**/*.dope'` checks a whole project.\n\n\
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
    #[command(flatten)]
    deny: Deny,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MessageFormat {
    Human,
    Json,
}

/// One file of the run, checked: its name as given, and what checking it gave (`Err`: why it could
/// not be read, or the glob that matches none).
struct File<'a> {
    name: String,
    path: Option<&'a Path>,
    checked: Result<Checked, String>,
}

pub fn run(args: Args) -> ExitCode {
    deny_warnings(&args.deny);
    let files = args.scenes.files();
    let checked: Vec<File> = files.iter().map(check).collect();
    let includers = includers(&checked);
    let codes = match args.message_format {
        MessageFormat::Human => checked.iter().map(|file| human(file, &includers, args.quiet)).collect(),
        MessageFormat::Json => json(&checked, &includers),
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

fn check(file: &Result<PathBuf, NoMatch>) -> File<'_> {
    match file {
        Ok(path) => File {
            name: path.display().to_string(),
            path: Some(path),
            checked: inbetween::check_file_or_fragment(&FileLoader, path, allowed()),
        },
        Err(no_match) => File {
            name: no_match.pattern.clone(),
            path: None,
            checked: Err(no_match.message.clone()),
        },
    }
}

/// Each file the run's scenes read (by its canonical path) → the scenes that read it, as named.
fn includers(files: &[File]) -> HashMap<PathBuf, Vec<String>> {
    let mut includers: HashMap<PathBuf, Vec<String>> = HashMap::new();
    for file in files {
        let Ok(checked) = &file.checked else { continue };
        if checked.fragment {
            continue;
        }
        for read in checked.files.iter().skip(1) {
            let scenes = includers.entry(canonical(read)).or_default();
            if !scenes.contains(&file.name) {
                scenes.push(file.name.clone());
            }
        }
    }
    includers
}

fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The scenes of the run that include a fragment.
fn included_by<'a>(file: &File, includers: &'a HashMap<PathBuf, Vec<String>>) -> &'a [String] {
    file.path
        .and_then(|path| includers.get(&canonical(path)))
        .map_or(&[], Vec::as_slice)
}

/// One file for people: its diagnostics on stderr (only errors when `quiet`), then `ok — …` (a
/// fragment: `fragment ok, included by …`) on stdout (not when `quiet`) or the error count; `Err`
/// where standard output cannot be written.
fn human(file: &File, includers: &HashMap<PathBuf, Vec<String>>, quiet: bool) -> std::io::Result<u8> {
    let checked = match &file.checked {
        Ok(checked) => checked,
        Err(message) => {
            stderr!("error: {message}");
            return Ok(EXIT_USAGE);
        }
    };
    let path = file.path.unwrap_or(Path::new(&file.name));
    if let Err(code) = judge(path, checked, quiet, "") {
        return Ok(code);
    }
    if quiet {
        return Ok(0);
    }
    let Some(sheet) = &checked.sheet else {
        let scenes = included_by(file, includers);
        if scenes.is_empty() {
            say(format_args!(
                "{}: fragment ok (no `film` header), included by no scene checked here",
                path.display()
            ))?;
        } else {
            say(format_args!(
                "{}: fragment ok, included by {}",
                path.display(),
                scenes.join(", ")
            ))?;
        }
        return Ok(0);
    };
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
fn json(files: &[File], includers: &HashMap<PathBuf, Vec<String>>) -> std::io::Result<Vec<u8>> {
    let (mut ok, mut errors, mut warnings) = (0, 0, 0);
    let mut codes = Vec::new();
    for file in files {
        let name = &file.name;
        let checked = match &file.checked {
            Ok(c) => c,
            Err(message) => {
                let unreadable = file_json(name, FileStatus::Unreadable, 0, 0, Some(message));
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
        let status = match (e, w) {
            (0, 1..) if denies_warnings() => FileStatus::Denied,
            (0, _) => FileStatus::Ok,
            _ => FileStatus::Errors,
        };
        let line = if checked.fragment {
            fragment_json(name, status, e, w, included_by(file, includers))
        } else {
            file_json(name, status, e, w, None)
        };
        say(format_args!("{line}"))?;
        ok += usize::from(status == FileStatus::Ok);
        errors += e;
        warnings += w;
        codes.push(if status == FileStatus::Ok { 0 } else { EXIT_SCENE });
    }
    say(format_args!("{}", summary_json(files.len(), ok, errors, warnings)))?;
    Ok(codes)
}
