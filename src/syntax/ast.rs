//! The scene as written: items and statements with their spans. Repeated attributes (two `width`s on a
//! stroke) are kept as lists; `resolve` decides what is an error.

use crate::diag::Span;
use crate::model::taper::{LAWS, LawForm};
use crate::model::{Interpolation, Taper};
use glam::DVec2;

/// A value and where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

/// A parsed scene file, items in source order.
#[derive(Debug, Clone, Default)]
pub struct SceneAst {
    pub items: Vec<Item>,
    /// Every comment, in source order, its text from `#` or `//` to the end of its line: layout is not
    /// in the AST, but what the author wrote is (the formatter lays out [`tokens`](super::tokens),
    /// which hold both).
    pub comments: Vec<Spanned<String>>,
}

#[derive(Debug, Clone)]
pub enum Item {
    Film(FilmAst),
    /// `include "path"`: replaced by the included file's items before names are resolved.
    Include(IncludeAst),
    /// `sound NAME from "file.wav" at F …`: a sound placed on the film.
    Sound(SoundAst),
    /// `drawings from "art.svg"`: one drawing per top-level layer, defined when the file is read.
    Drawings(ArtworkAst),
    Drawing(DrawingAst),
    Sequence(SequenceAst),
    Skeleton(SkeletonAst),
    Control(ControlAst),
    /// `motion NAME { … }`, or `motion NAME from "file"` (replaced by the file's block before names are
    /// resolved).
    Motion(MotionAst),
    Cel(CelAst),
    Camera(CameraAst),
}

#[derive(Debug, Clone)]
pub struct FilmAst {
    pub span: Span,
    pub title: Spanned<String>,
    pub stmts: Vec<FilmStmt>,
}

#[derive(Debug, Clone)]
pub enum FilmStmt {
    Size {
        span: Span,
        width: Spanned<u64>,
        height: Spanned<u64>,
    },
    Rate(Spanned<f64>),
    Frames(Spanned<u64>),
    /// `None` is a transparent background.
    Background(Spanned<Option<String>>),
    Verify {
        span: Span,
        frames: Vec<Spanned<u64>>,
    },
    /// `audio 48000`: the sample rate of the film's sound.
    Audio(Spanned<u64>),
}

#[derive(Debug, Clone)]
pub struct IncludeAst {
    pub span: Span,
    pub path: Spanned<String>,
}

/// `sound NAME from "file.wav" at F [gain G] [trim A..B]`, options repeated as written.
#[derive(Debug, Clone)]
pub struct SoundAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub path: Spanned<String>,
    pub at: Spanned<u64>,
    pub gains: Vec<Spanned<f64>>,
    pub trims: Vec<Spanned<Trim>>,
}

/// `trim A..B`: the seconds of a file kept, from `start` to `end` (to the file's end without one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    pub start: f64,
    pub end: Option<f64>,
}

/// `lipsync "line1.dat" at F { PHONEME drawing … }` in a cel: keys at the file's phoneme changes.
#[derive(Debug, Clone)]
pub struct LipsyncAst {
    pub span: Span,
    pub path: Spanned<String>,
    pub at: Spanned<u64>,
    /// Each phoneme (or mouth shape) and the drawing it shows, as written.
    pub map: Vec<(Spanned<String>, Spanned<String>)>,
    /// How many of the cel's timeline statements come before it: where its keys go.
    pub index: usize,
}

#[derive(Debug, Clone)]
pub struct DrawingAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub stmts: Vec<DrawingStmt>,
    /// `from "file.svg#id" ...`: the drawing is imported (then `stmts` is empty).
    pub artwork: Option<ArtworkAst>,
}

/// `from "file.svg[#id]" [tolerance T] [scale S] [translate (dx, dy)]`, options repeated as written.
#[derive(Debug, Clone)]
pub struct ArtworkAst {
    pub span: Span,
    /// The path as written, `#fragment` included.
    pub path: Spanned<String>,
    pub tolerances: Vec<Spanned<f64>>,
    pub scales: Vec<Spanned<f64>>,
    pub translates: Vec<Spanned<DVec2>>,
    /// For a drawing defined by `drawings from`: the id of its layer (the path names no fragment).
    pub layer: Option<String>,
}

#[derive(Debug, Clone)]
pub enum DrawingStmt {
    Pen {
        span: Span,
        widths: Vec<Spanned<f64>>,
        colors: Vec<Spanned<String>>,
    },
    Stroke(StrokeAst),
    Fill(FillAst),
    Use {
        span: Span,
        name: Spanned<String>,
        translate: Option<Spanned<DVec2>>,
    },
}

#[derive(Debug, Clone)]
pub struct StrokeAst {
    pub span: Span,
    pub closed: bool,
    pub points: Vec<Spanned<DVec2>>,
    pub widths: Vec<Spanned<f64>>,
    pub colors: Vec<Spanned<String>>,
}

#[derive(Debug, Clone)]
pub struct FillAst {
    pub span: Span,
    pub points: Vec<Spanned<DVec2>>,
    pub color: Option<Spanned<String>>,
}

/// When a key happens: an absolute frame, or a count of frames after the timeline's cursor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Time {
    At(u64),
    After(u64),
}

#[derive(Debug, Clone, PartialEq)]
pub enum LawAst {
    /// A law without parameters, by the word the scene writes (`linear`, `ease-in`, `hold`, …): the
    /// word of its row of `model::taper::LAWS`.
    Word(&'static str),
    CubicBezier([Spanned<f64>; 4]),
    Steps(Spanned<u64>),
}

impl LawAst {
    /// The word the scene wrote (`steps` for `steps(4)`).
    pub fn word(&self) -> &'static str {
        let form = match self {
            LawAst::Word(w) => return w,
            LawAst::CubicBezier(_) => LawForm::CubicBezier,
            LawAst::Steps(_) => LawForm::Steps,
        };
        LAWS.iter().find(|l| l.form == form).map_or("", |l| l.word)
    }

    /// The law as written, before `resolve` checks its parameters (for the language server, which
    /// shows a law's formula even in a scene that does not check).
    pub fn taper(&self) -> Option<Taper> {
        match self {
            LawAst::Word(w) => Taper::named(w),
            LawAst::CubicBezier([x1, y1, x2, y2]) => Some(Taper::CubicBezier {
                x1: x1.value,
                y1: y1.value,
                x2: x2.value,
                y2: y2.value,
            }),
            LawAst::Steps(n) => Some(Taper::Steps(n.value as u32)),
        }
    }
}

#[derive(Debug, Clone)]
pub struct RotateAst {
    pub span: Span,
    pub degrees: Spanned<f64>,
    pub about: Option<Spanned<DVec2>>,
}

#[derive(Debug, Clone)]
pub struct KeyAst {
    pub span: Span,
    pub time: Spanned<Time>,
    pub drawing: Spanned<String>,
    pub laws: Vec<Spanned<LawAst>>,
    pub rotates: Vec<RotateAst>,
    /// `skeleton name`: the key drawing's own reference skeleton.
    pub skeletons: Vec<Spanned<String>>,
}

/// A statement of a timeline: a key of kind `K` (a cel's key, a control frame, a camera key), a hold,
/// or (in cels and sequences only: the grammar has no other place for it) a play of a sequence.
#[derive(Debug, Clone)]
pub enum TimelineStmt<K = KeyAst> {
    Key(K),
    Hold {
        span: Span,
        frames: Spanned<u64>,
    },
    Play {
        span: Span,
        name: Spanned<String>,
        at: Option<Spanned<u64>>,
        times: Option<Spanned<u64>>,
    },
}

#[derive(Debug, Clone)]
pub struct SequenceAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub length: Option<Spanned<u64>>,
    pub stmts: Vec<TimelineStmt>,
}

#[derive(Debug, Clone)]
pub struct CelAst {
    pub span: Span,
    pub name: Spanned<String>,
    /// Repeated options are kept so `sheet` can report them.
    pub levels: Vec<Spanned<u64>>,
    pub skeletons: Vec<Spanned<String>>,
    pub controls: Vec<Spanned<String>>,
    /// `joints` or `positions`: how the cel's reference skeletons in-between.
    pub interpolations: Vec<Spanned<Interpolation>>,
    pub stmts: Vec<TimelineStmt>,
    /// `lipsync` statements, replaced by keys in `stmts` before names are resolved.
    pub lipsyncs: Vec<LipsyncAst>,
}

/// One `core … plus … minus …` triple of a skeleton.
#[derive(Debug, Clone)]
pub struct PieceAst {
    pub span: Span,
    /// `attach P.N`: piece P (from 1), node CN.
    pub attach: Option<Spanned<NodeRef>>,
    pub core: Vec<Spanned<DVec2>>,
    pub plus: Vec<Spanned<DVec2>>,
    pub minus: Vec<Spanned<DVec2>>,
}

/// `P.N` as written: piece P (counted from 1), node CN (counted from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeRef {
    pub piece: u64,
    pub node: u64,
}

#[derive(Debug, Clone)]
pub struct SkeletonAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub pieces: Vec<PieceAst>,
}

/// A control frame's pose: a named skeleton, or one written in place.
#[derive(Debug, Clone)]
pub enum PoseAst {
    Named(Spanned<String>),
    Inline { span: Span, pieces: Vec<PieceAst> },
}

/// A control frame: a skeleton pose at a frame.
#[derive(Debug, Clone)]
pub struct ControlKeyAst {
    pub span: Span,
    pub time: Spanned<Time>,
    pub pose: PoseAst,
    pub laws: Vec<Spanned<LawAst>>,
}

pub type ControlStmt = TimelineStmt<ControlKeyAst>;

#[derive(Debug, Clone)]
pub struct ControlAst {
    pub span: Span,
    pub name: Spanned<String>,
    /// `joints` or `positions` after the name.
    pub interpolation: Option<Spanned<Interpolation>>,
    pub stmts: Vec<ControlStmt>,
    /// Camera blocks on the skeleton (one is allowed; `sheet` reports more).
    pub cameras: Vec<CameraAst>,
    /// `from motion NAME on SKELETON …`: the control frames come from a motion (then `stmts` is empty).
    pub motion: Option<MotionUseAst>,
}

/// `from motion walk on bob_rest [at F] [times N] [speed S] [amplitude A] [mirror]`.
#[derive(Debug, Clone)]
pub struct MotionUseAst {
    pub span: Span,
    pub motion: Spanned<String>,
    pub skeleton: Spanned<String>,
    /// Repeated options are kept so `resolve` can report them.
    pub at: Vec<Spanned<u64>>,
    pub times: Vec<Spanned<u64>>,
    pub speed: Vec<Spanned<f64>>,
    pub amplitude: Vec<Spanned<f64>>,
    pub mirror: Option<Span>,
    /// `root off`.
    pub root_off: Option<Span>,
}

/// A motion of the library of movements, as written (`from`: to be read from that file).
#[derive(Debug, Clone)]
pub struct MotionAst {
    pub span: Span,
    pub name: Spanned<String>,
    pub from: Option<Spanned<String>>,
    /// `blend A B T`.
    pub blend: Option<BlendAst>,
    /// `nodes …`: core node counts per piece, each with its `attach`, if any.
    pub nodes: Vec<(Spanned<u64>, Option<Spanned<NodeRef>>)>,
    pub keys: Vec<MotionKeyAst>,
}

/// `blend A B T`: two motions mixed.
#[derive(Debug, Clone)]
pub struct BlendAst {
    pub span: Span,
    pub a: Spanned<String>,
    pub b: Spanned<String>,
    pub t: Spanned<f64>,
}

#[derive(Debug, Clone)]
pub struct MotionKeyAst {
    pub span: Span,
    pub frame: Spanned<u64>,
    pub laws: Vec<Spanned<LawAst>>,
    pub pieces: Vec<MotionPieceAst>,
}

#[derive(Debug, Clone)]
pub struct MotionPieceAst {
    pub span: Span,
    pub root: Spanned<DVec2>,
    pub plus: Spanned<DVec2>,
    pub minus: Spanned<DVec2>,
    pub bones: Vec<MotionBoneAst>,
}

#[derive(Debug, Clone)]
pub struct MotionBoneAst {
    pub span: Span,
    pub index: Spanned<u64>,
    pub turn: Spanned<f64>,
    pub stretch: Spanned<f64>,
    pub plus: Spanned<DVec2>,
    pub minus: Spanned<DVec2>,
}

#[derive(Debug, Clone)]
pub struct CameraKeyAst {
    pub span: Span,
    pub time: Spanned<Time>,
    pub pans: Vec<Spanned<f64>>,
    pub tilts: Vec<Spanned<f64>>,
    pub zooms: Vec<Spanned<f64>>,
    pub rotates: Vec<Spanned<f64>>,
    pub laws: Vec<Spanned<LawAst>>,
}

pub type CameraStmt = TimelineStmt<CameraKeyAst>;

#[derive(Debug, Clone)]
pub struct CameraAst {
    pub span: Span,
    /// The pivot of a control sequence's camera (`camera about (x, y)`); the film's camera has none.
    pub about: Option<Spanned<DVec2>>,
    pub stmts: Vec<CameraStmt>,
}

/// What every kind of key has: where it was written, when it happens and the law that leaves it. The
/// one timeline expander of `resolve` reads keys through this.
pub trait Timed {
    fn span(&self) -> Span;
    fn time(&self) -> &Spanned<Time>;
    fn laws(&self) -> &[Spanned<LawAst>];
}

macro_rules! timed {
    ($($ty:ty),*) => {$(
        impl Timed for $ty {
            fn span(&self) -> Span {
                self.span
            }
            fn time(&self) -> &Spanned<Time> {
                &self.time
            }
            fn laws(&self) -> &[Spanned<LawAst>] {
                &self.laws
            }
        }
    )*};
}
timed!(KeyAst, ControlKeyAst, CameraKeyAst);
