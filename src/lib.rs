//! inbetween: a headless batch key-frame film renderer after Burtnyk & Wein (CACM 1976).
//!
//! The pipeline, one module per stage, data flowing one way (see ARCHITECTURE.md):
//! `syntax` (text → AST) → `sheet` (AST → resolved [`sheet::Sheet`], every user error) → per frame, pure
//! and infallible: `tween` (key frames → each cel's drawing) → `camera` → `compose` (a
//! [`compose::Frame`] in plane order) → `raster` (tiny-skia) → `export` (files); `batch` runs frames in
//! parallel. `diag` carries spans and diagnostics across all of them; `taper` holds the laws.

pub mod animate;
pub mod batch;
pub mod camera;
pub mod compose;
pub mod diag;
pub mod export;
pub mod overview;
pub mod raster;
pub mod sheet;
pub mod skeleton;
pub mod syntax;
pub mod taper;
pub mod tween;
pub mod vector;
pub mod verify;

use diag::{Diagnostic, Sources};
use sheet::Sheet;

/// A scene file checked end to end: its sources (to render diagnostics), every diagnostic, and the
/// sheet when there were no errors.
pub struct Checked {
    pub sources: Sources,
    pub diagnostics: Vec<Diagnostic>,
    pub sheet: Option<Sheet>,
}

/// Parses and resolves scene text. Never panics, whatever the text.
pub fn check(name: &str, text: &str) -> Checked {
    let mut sources = Sources::new();
    let file = sources.add(name, text);
    match syntax::parse(file, text) {
        Err(diagnostics) => Checked {
            sources,
            diagnostics,
            sheet: None,
        },
        Ok(ast) => {
            let resolved = sheet::resolve(&ast);
            Checked {
                sources,
                diagnostics: resolved.diagnostics,
                sheet: resolved.sheet,
            }
        }
    }
}
