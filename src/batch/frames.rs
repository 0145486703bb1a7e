//! Which frames: `FrameSpec`, the frames as the command line writes them (`0,12..16,30`), resolved
//! against a film to a `FrameSet`, a range or a list.

use std::ops::Range;

/// Frames to work on: a range or a list, ascending without repeats.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameSet {
    Range(Range<u32>),
    List(Vec<u32>),
}

impl From<Range<u32>> for FrameSet {
    fn from(range: Range<u32>) -> Self {
        FrameSet::Range(range)
    }
}

impl FrameSet {
    /// A range as the command line writes it (`10..20`, `10..`, `..20`), open ends filled from a film of
    /// `total` frames; an empty range or one past the film is an error.
    pub fn bounded(start: Option<u32>, end: Option<u32>, total: u32) -> Result<FrameSet, String> {
        let (start, end) = (start.unwrap_or(0), end.unwrap_or(total));
        if start >= end {
            return Err(format!("the frame range {start}..{end} is empty"));
        }
        if end > total {
            return Err(format!(
                "the frame range {start}..{end} reaches past the film, which has frames 0..{total}"
            ));
        }
        Ok(FrameSet::Range(start..end))
    }

    pub fn len(&self) -> usize {
        match self {
            FrameSet::Range(r) => r.len(),
            FrameSet::List(l) => l.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The frames in order.
    pub fn frames(&self) -> Vec<u32> {
        match self {
            FrameSet::Range(r) => r.clone().collect(),
            FrameSet::List(l) => l.clone(),
        }
    }

    /// The first frame past the end of the film (of `total` frames), if any.
    pub fn past(&self, total: u32) -> Option<u32> {
        match self {
            FrameSet::Range(r) => (r.end > total).then(|| r.start.max(total)),
            FrameSet::List(l) => l.iter().copied().find(|&f| f >= total),
        }
    }
}

/// Frames as the command line writes them: `12`, `10..20` (half-open), `10..=20`, `10..`, `..20`, and
/// lists of these, `0,12..16,30`. Open ends are filled from the film when resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameSpec {
    /// Each part: whether it was one frame, its start and its (exclusive) end.
    parts: Vec<(bool, Option<u32>, Option<u32>)>,
}

impl std::str::FromStr for FrameSpec {
    type Err = String;

    fn from_str(text: &str) -> Result<FrameSpec, String> {
        let num = |s: &str| {
            s.trim()
                .parse::<u32>()
                .map_err(|_| format!("`{}` is not a frame number", s.trim()))
        };
        let opt = |s: &str| {
            if s.trim().is_empty() {
                Ok(None)
            } else {
                num(s).map(Some)
            }
        };
        let mut parts = Vec::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            parts.push(if let Some((a, b)) = part.split_once("..=") {
                let end = num(b)?.checked_add(1).ok_or("frame number too large")?;
                (false, opt(a)?, Some(end))
            } else if let Some((a, b)) = part.split_once("..") {
                (false, opt(a)?, opt(b)?)
            } else {
                let n = num(part)?;
                (true, Some(n), Some(n.checked_add(1).ok_or("frame number too large")?))
            });
        }
        if parts.is_empty() {
            return Err("no frames listed".into());
        }
        Ok(FrameSpec { parts })
    }
}

impl FrameSpec {
    /// The frames of a film of `total` frames: every part must be non-empty and inside the film.
    pub fn resolve(&self, total: u32) -> Result<FrameSet, String> {
        let mut sets = Vec::new();
        for &(single, start, end) in &self.parts {
            let start_frame = start.unwrap_or(0);
            if single && start_frame >= total {
                return Err(format!(
                    "frame {start_frame} is past the film's last frame, {}",
                    total.saturating_sub(1)
                ));
            }
            sets.push(FrameSet::bounded(start, end, total)?);
        }
        if let [FrameSet::Range(r)] = sets.as_slice() {
            return Ok(FrameSet::Range(r.clone()));
        }
        let mut frames: Vec<u32> = sets.iter().flat_map(FrameSet::frames).collect();
        frames.sort_unstable();
        frames.dedup();
        Ok(FrameSet::List(frames))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_specs_resolve_against_the_film() {
        let spec = |t: &str| t.parse::<FrameSpec>().unwrap();
        assert_eq!(spec("10..").resolve(12), Ok(FrameSet::Range(10..12)));
        assert_eq!(spec("3,0..2,1").resolve(12), Ok(FrameSet::List(vec![0, 1, 3])));
        assert_eq!(spec("..=1").resolve(12), Ok(FrameSet::Range(0..2)));
        assert_eq!(
            spec("48").resolve(48),
            Err("frame 48 is past the film's last frame, 47".to_string())
        );
        assert!(spec("5..40").resolve(12).unwrap_err().contains("reaches past the film"));
        assert!(spec("5..5").resolve(12).unwrap_err().contains("is empty"));
        assert!(
            "x".parse::<FrameSpec>()
                .unwrap_err()
                .contains("`x` is not a frame number")
        );
    }
}
