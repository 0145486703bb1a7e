//! Frame-number patterns: `shot_####.png`, `shot_%04d.png`, or a single file name.

use super::Format;
use std::fmt;
use std::path::{Path, PathBuf};

/// A file name pattern with a frame-number placeholder: a run of `#` (`shot_####.png`, width = count) or
/// printf-style `%04d` / `%d`. Without a placeholder it names a single file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramePattern {
    prefix: String,
    suffix: String,
    /// Zero-padded width; `None` when there is no placeholder.
    width: Option<usize>,
    pub format: Format,
    /// The pattern as written.
    text: String,
}

/// Why a pattern cannot be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PatternError(pub String);

impl fmt::Display for PatternError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl FramePattern {
    pub fn parse(pattern: &str) -> Result<FramePattern, PatternError> {
        let ext = Path::new(pattern)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let format = match ext.as_deref() {
            Some(ext) => Format::still(ext).map_err(PatternError)?,
            None => {
                return Err(PatternError(format!(
                    "`{pattern}` has no extension; name the output like `out/shot_####.png`"
                )));
            }
        };
        let hashes = pattern.find('#').map(|start| {
            let len = pattern[start..].chars().take_while(|&c| c == '#').count();
            (start, len)
        });
        let printf = find_printf(pattern);
        let (start, len, width) = match (hashes, printf) {
            (Some(_), Some(_)) => {
                return Err(PatternError(format!(
                    "`{pattern}` has both `#` and `%d` placeholders; use one"
                )));
            }
            (Some((start, len)), None) => {
                if pattern[start + len..].contains('#') {
                    return Err(PatternError(format!("`{pattern}` has more than one `#` placeholder")));
                }
                (start, len, Some(len))
            }
            (None, Some((start, len, width))) => (start, len, Some(width)),
            (None, None) => {
                return Ok(FramePattern {
                    prefix: pattern.to_string(),
                    suffix: String::new(),
                    width: None,
                    format,
                    text: pattern.to_string(),
                });
            }
        };
        Ok(FramePattern {
            prefix: pattern[..start].to_string(),
            suffix: pattern[start + len..].to_string(),
            width,
            format,
            text: pattern.to_string(),
        })
    }

    /// Standard output (`-`), for one frame in `format`.
    pub fn stdout(format: Format) -> FramePattern {
        FramePattern {
            prefix: "-".into(),
            suffix: String::new(),
            width: None,
            format,
            text: "-".into(),
        }
    }

    /// The pattern as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The file-name part of the pattern as written (`f_####.png`).
    pub fn file_name_pattern(&self) -> String {
        Path::new(&self.text)
            .file_name()
            .map_or_else(|| self.text.clone(), |n| n.to_string_lossy().into_owned())
    }

    /// The frame number of a file this pattern names, if it names it (the placeholder in the file name).
    pub fn frame_of(&self, path: &Path) -> Option<u32> {
        let width = self.width?;
        let text = path.to_str()?;
        let digits = text
            .strip_prefix(self.prefix.as_str())?
            .strip_suffix(self.suffix.as_str())?;
        let all_digits = !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit());
        (all_digits && digits.len() >= width)
            .then(|| digits.parse().ok())
            .flatten()
    }

    /// Whether the pattern numbers its files (and so can hold more than one frame).
    pub fn is_sequence(&self) -> bool {
        self.width.is_some()
    }

    /// The file of one frame.
    pub fn path(&self, frame: u32) -> PathBuf {
        match self.width {
            Some(w) => PathBuf::from(format!("{}{:0w$}{}", self.prefix, frame, self.suffix, w = w)),
            None => PathBuf::from(&self.prefix),
        }
    }
}

/// Finds `%d` or `%0Nd`: (start, length, width).
fn find_printf(pattern: &str) -> Option<(usize, usize, usize)> {
    let bytes = pattern.as_bytes();
    let mut i = 0;
    while let Some(off) = pattern[i..].find('%') {
        let start = i + off;
        let mut j = start + 1;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        if j < bytes.len() && bytes[j] == b'd' {
            let digits = &pattern[start + 1..j];
            let width = digits.trim_start_matches('0').parse().unwrap_or(1).clamp(1, 12);
            return Some((start, j + 1 - start, width));
        }
        i = start + 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_name_frames() {
        let p = FramePattern::parse("out/shot_####.png").unwrap();
        assert_eq!(p.path(7), PathBuf::from("out/shot_0007.png"));
        assert_eq!(p.path(123456), PathBuf::from("out/shot_123456.png"));
        let p = FramePattern::parse("f%04d.png").unwrap();
        assert_eq!(p.path(12), PathBuf::from("f0012.png"));
        let p = FramePattern::parse("f%d.PNG").unwrap();
        assert_eq!(p.path(12), PathBuf::from("f12.PNG"));
        let p = FramePattern::parse("still.png").unwrap();
        assert!(!p.is_sequence());
        assert_eq!(p.path(3), PathBuf::from("still.png"));
    }

    #[test]
    fn bad_patterns_say_why() {
        assert!(FramePattern::parse("out/shot.tif").unwrap_err().0.contains("`.tif`"));
        assert!(FramePattern::parse("out/shot").is_err());
        assert!(FramePattern::parse("a_##_#.png").is_err());
        assert!(FramePattern::parse("a_##_%02d.png").is_err());
    }
}
