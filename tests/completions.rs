//! `inbetween completions SHELL` and `inbetween man`: generated from the clap definitions, so they
//! name every command.

use std::process::Command;

fn run(args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(args)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn completions_name_every_command_for_each_shell() {
    for shell in ["bash", "zsh", "fish"] {
        let (code, out) = run(&["completions", shell]);
        assert_eq!(code, Some(0), "{shell}");
        for command in ["render", "check", "fmt", "lsp", "message-format"] {
            assert!(out.contains(command), "{shell} completes {command}");
        }
    }
    assert_eq!(run(&["completions", "tcsh"]).0, Some(2));
}

#[test]
fn man_pages_are_roff() {
    let (code, out) = run(&["man"]);
    assert_eq!(code, Some(0));
    assert!(
        out.starts_with(".ie") || out.contains(".TH inbetween"),
        "{}",
        &out[..200.min(out.len())]
    );
    assert!(out.contains("render") && out.contains("fmt"));
    let (code, out) = run(&["man", "check"]);
    assert_eq!(code, Some(0));
    assert!(
        out.contains(".TH inbetween-check") && out.contains("message\\-format"),
        "{out}"
    );
    assert_eq!(run(&["man", "nope"]).0, Some(2));
}

#[test]
fn png_compression_help_says_what_best_does() {
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["render", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(
        help.contains("best") && help.contains("zlib levels 6 and 9") && !help.contains("zlib level 9, smallest"),
        "{help}"
    );
    let (_, man) = run(&["man", "render"]);
    assert!(man.contains("zlib levels 6 and 9"), "{man}");
}
