//! `inbetween motion export`: a control sequence saved in normalized form, for the library of movements.

use super::args::{Quiet, Scene};
use super::scene::{load, output_failed, plural, usage};
use inbetween::geom::motion::normalize;
use inbetween::{export, syntax};
use std::path::PathBuf;
use std::process::ExitCode;

/// Save and reuse movements (the paper's library of movements)
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    Export(ExportArgs),
}

/// Write a control sequence in normalized form as a `.motion` file
#[derive(clap::Args)]
#[command(
    long_about = "Write a control sequence of a scene in normalized form: per control frame and bone, its \
        turn relative to its parent bone as a change from the rest skeleton, its stretch, its boundary nodes \
        as ratios of their rest offsets, and the root's move in units of the skeleton's size (the sum of its \
        rest core bone lengths). Control-frame times and laws are kept; a camera on the control sequence is \
        not part of the motion. The file is a `motion NAME { … }` block of the dope-sheet language, which a \
        scene reads with `motion NAME from \"FILE\"` and applies with `control X from motion NAME on SKELETON`.",
    after_help = "Exit status: 0 success, 1 the scene has errors, 2 bad usage, 3 the file could not be written.\n\n\
        Examples:\n  inbetween motion export scenes/arm.dope --control swing -o motions/swing.motion\n  \
        inbetween motion export scenes/arm.dope --control swing --rest arm_rest -o -"
)]
struct ExportArgs {
    #[command(flatten)]
    scene: Scene,
    /// The control sequence to save
    #[arg(long, value_name = "NAME")]
    control: String,
    /// The rest skeleton the motion is measured from (default: the control sequence's first pose)
    #[arg(long, value_name = "SKELETON")]
    rest: Option<String>,
    /// The motion's name in the file (default: the control sequence's)
    #[arg(long, value_name = "NAME")]
    name: Option<String>,
    /// The file to write (`-`: standard output)
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    #[command(flatten)]
    quiet: Quiet,
}

pub fn run(args: Args) -> ExitCode {
    let Action::Export(args) = args.action;
    let scene = match load(&args.scene.scene, true, "") {
        Ok(scene) => scene,
        Err(code) => return code,
    };
    let sheet = &scene.sheet;
    let Some(control) = sheet.controls.iter().find(|c| c.name == args.control) else {
        let names: Vec<&str> = sheet.controls.iter().map(|c| c.name.as_str()).collect();
        return usage(&format!(
            "the scene has no control sequence `{}` (it has: {})",
            args.control,
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        ));
    };
    let first = control.keys[0].pose.clone();
    let rest = match &args.rest {
        None => first.clone(),
        Some(name) => match sheet.skeletons.iter().find(|(n, _)| n == name) {
            Some((_, s)) if s.shape() == first.shape() => s.clone(),
            Some(_) => {
                return usage(&format!(
                    "the skeleton `{name}` does not have the pieces and node counts of `{}`",
                    args.control
                ));
            }
            None => return usage(&format!("the scene has no skeleton `{name}`")),
        },
    };
    let poses: Vec<_> = control.keys.iter().map(|k| (k.frame, k.taper, &*k.pose)).collect();
    let motion = normalize(&poses, &rest);
    let name = args.name.as_deref().unwrap_or(&control.name);
    if !name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    {
        return usage(&format!(
            "`{name}` is not a name (letters, digits and `_`, not starting with a digit)"
        ));
    }
    let rest_name = args
        .rest
        .as_deref()
        .map_or("its first pose".to_string(), |r| format!("`{r}`"));
    let note = format!(
        "the control sequence `{}` of {}, measured from {rest_name} (size {:.3} px)",
        control.name,
        args.scene.scene.display(),
        inbetween::geom::motion::size(&rest)
    );
    let text = motion.to_text(name, &note);
    let text = syntax::format(inbetween::diag::FileId(0), &text).unwrap_or(text);
    if let Err(e) = export::write_file_creating(&args.output, text.as_bytes()) {
        return output_failed(&e);
    }
    if args.output.as_os_str() != "-" && !args.quiet.quiet {
        stderr!(
            "wrote the motion `{name}` ({}) to {}",
            plural(motion.keys.len(), "control frame"),
            args.output.display()
        );
    }
    ExitCode::SUCCESS
}
