//! `inbetween new NAME`: a small, commented starter scene (one cel, two keys, a skeleton and a control
//! sequence) that checks and renders as written, so a first film starts from something that works.

use super::args::Quiet;
use super::scene::{EXIT_OUTPUT, EXIT_USAGE};
use std::path::PathBuf;
use std::process::ExitCode;

/// Write a starter scene: NAME.dope (refuses to replace an existing file)
#[derive(clap::Args)]
pub struct Args {
    /// The scene's name or path; `.dope` is added when missing
    pub name: PathBuf,
    #[command(flatten)]
    quiet: Quiet,
}

/// The starter scene; `{title}` is replaced by the scene's name.
pub const STARTER: &str = include_str!("starter.dope");

pub fn run(args: Args) -> ExitCode {
    let mut path = args.name;
    if path.extension().is_none_or(|e| e != "dope") {
        path.as_mut_os_string().push(".dope");
    }
    let title = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().replace('"', "'"));
    if path.exists() || path.is_symlink() {
        stderr!("error: `{}` exists; `new` writes only new files", path.display());
        return ExitCode::from(EXIT_USAGE);
    }
    let text = STARTER.replace("{title}", &title);
    match inbetween::export::write_file_creating(&path, text.as_bytes()) {
        Ok(()) => {
            if !args.quiet.quiet {
                let scene = shell_word(&path.display().to_string());
                let output = shell_word(&format!("out/{title}_####.png"));
                stderr!("wrote {}: try `inbetween render {scene} -o {output}`", path.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            stderr!("error: {e}");
            ExitCode::from(EXIT_OUTPUT)
        }
    }
}

/// `word` as a POSIX shell reads it back as one word: as it is when it holds only characters no shell
/// treats specially, else in single quotes (a `'` inside written `'\''`).
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-./+=:,@%#".contains(c);
    if !word.is_empty() && word.chars().all(plain) && !word.starts_with('#') {
        return word.to_string();
    }
    format!("'{}'", word.replace('\'', "'\\''"))
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn a_word_with_spaces_or_quotes_is_quoted_for_the_shell() {
        assert_eq!(shell_word("shots/a_1.dope"), "shots/a_1.dope");
        assert_eq!(shell_word("out/a_####.png"), "out/a_####.png");
        assert_eq!(shell_word("my shot.dope"), "'my shot.dope'");
        assert_eq!(shell_word("it's.dope"), "'it'\\''s.dope'");
        assert_eq!(shell_word("$HOME"), "'$HOME'");
        assert_eq!(shell_word(""), "''");
    }
}
