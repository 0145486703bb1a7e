//! `inbetween completions SHELL` and `inbetween man`: shell completion scripts (clap_complete) and the
//! man page (clap_mangen), both generated from the same clap definitions as `--help`, so they never
//! fall behind the commands.

use std::io::Write;
use std::process::ExitCode;

/// Print a shell completion script (bash, zsh, fish, elvish or powershell)
#[derive(clap::Args)]
#[command(after_help = "Install, for example:\n  \
    inbetween completions bash > ~/.local/share/bash-completion/completions/inbetween\n  \
    inbetween completions zsh > ~/.zfunc/_inbetween\n  \
    inbetween completions fish > ~/.config/fish/completions/inbetween.fish")]
pub struct CompletionsArgs {
    /// The shell
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

/// Print the man page (roff) on stdout: of `inbetween`, or of one command (`motion export` too)
#[derive(clap::Args)]
#[command(after_help = "Install, for example:\n  \
    inbetween man > ~/.local/share/man/man1/inbetween.1\n  \
    inbetween man render > ~/.local/share/man/man1/inbetween-render.1   (then `man inbetween-render`)\n  \
    inbetween man motion export > ~/.local/share/man/man1/inbetween-motion-export.1")]
pub struct ManArgs {
    /// A command (`render`, `check`, …), or a command and its subcommand (`motion export`): its own
    /// page, `inbetween-COMMAND(1)` (`inbetween-motion-export(1)`)
    #[arg(value_name = "COMMAND")]
    command: Vec<String>,
}

pub fn completions(args: CompletionsArgs) -> ExitCode {
    let mut command = super::command();
    // Made whole first: clap_complete panics where its writer fails (a reader that closed stdout).
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "inbetween", &mut script);
    print(&script)
}

pub fn man(args: ManArgs) -> ExitCode {
    let mut command = super::command();
    let mut path: Vec<&str> = Vec::new();
    for name in &args.command {
        let Some(sub) = command.find_subcommand(name).cloned() else {
            let names: Vec<String> = command
                .get_subcommands()
                .filter(|c| c.get_name() != "help")
                .map(|c| format!("`{}`", c.get_name()))
                .collect();
            let message = match path.as_slice() {
                [] => format!("there is no command `{name}`; the commands are {}", names.join(", ")),
                _ if names.is_empty() => format!("`inbetween {}` has no subcommands", path.join(" ")),
                _ => format!(
                    "`inbetween {}` has no subcommand `{name}`; its subcommands are {}",
                    path.join(" "),
                    names.join(", ")
                ),
            };
            return super::scene::usage(&message);
        };
        path.push(name);
        command = sub;
    }
    if !path.is_empty() {
        // The page is `inbetween-NAME[-SUB]`, its synopsis `inbetween NAME [SUB] …`.
        let page: &'static str = format!("inbetween-{}", path.join("-")).leak();
        command = command.name(page).bin_name(format!("inbetween {}", path.join(" ")));
    }
    let mut page = Vec::new();
    if let Err(e) = clap_mangen::Man::new(command).render(&mut page) {
        return super::scene::output_failed(&e);
    }
    print(&page)
}

/// Writes `bytes` on standard output.
fn print(bytes: &[u8]) -> ExitCode {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => ExitCode::from(super::scene::stdout_failed(&e)),
    }
}
