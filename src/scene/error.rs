//! Errors in scene input, displayed as `file:line:col: message`.

use std::fmt;
use std::path::{Path, PathBuf};

/// What is wrong with an input file, and where; or, rarely, what kept the machine from
/// loading it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadError {
    pub path: PathBuf,
    /// 1-based line and column, where the problem has a position.
    pub pos: Option<(u32, u32)>,
    pub message: String,
    /// The machine, not the input, failed (a thread could not be started): the same run
    /// may succeed when retried.
    pub retryable: bool,
}

impl LoadError {
    pub fn at(path: &Path, pos: (u32, u32), message: impl Into<String>) -> LoadError {
        LoadError { path: path.to_path_buf(), pos: Some(pos), message: message.into(), retryable: false }
    }

    pub fn file(path: &Path, message: impl Into<String>) -> LoadError {
        LoadError { path: path.to_path_buf(), pos: None, message: message.into(), retryable: false }
    }

    /// A failure of the machine while loading `path` (see [`LoadError::retryable`]).
    pub fn resource(path: &Path, message: impl Into<String>) -> LoadError {
        LoadError { retryable: true, ..LoadError::file(path, message) }
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.pos {
            Some((line, col)) => {
                write!(f, "{}:{line}:{col}: {}", self.path.display(), self.message)
            }
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for LoadError {}

/// The longest echoed value, in characters: an error stays one short line.
const MAX_ECHO: usize = 40;

/// `value` as an error message echoes it: control characters escaped (a newline or a
/// terminal escape never reaches the terminal raw) and cut to `MAX_ECHO` characters
/// with "…".
pub fn echo(value: &str) -> String {
    let mut out = String::new();
    for (k, c) in value.chars().enumerate() {
        if k == MAX_ECHO {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// The candidate closest to `word` (case-insensitive edit distance at most 2, or a
/// prefix), for "did you mean" hints.
pub fn suggest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let w = word.to_ascii_lowercase();
    candidates
        .iter()
        .map(|c| (edit_distance(&w, &c.to_ascii_lowercase()), *c))
        .filter(|(d, c)| *d <= 2 || (w.len() >= 3 && c.to_ascii_lowercase().starts_with(&w)))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Levenshtein distance.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        let names = ["Lambertian", "Phong", "Glass"];
        assert_eq!(suggest("Glas", &names), Some("Glass"));
        assert_eq!(suggest("phnog", &names), Some("Phong"));
        assert_eq!(suggest("Lamb", &names), Some("Lambertian"));
        assert_eq!(suggest("Mirror", &names), None);
    }

    #[test]
    fn echoed_values_are_short_and_escaped() {
        assert_eq!(echo("Glas"), "Glas");
        assert_eq!(echo("a\nb\u{1b}[31m"), "a\\nb\\u{1b}[31m");
        let long = "x".repeat(100);
        assert_eq!(echo(&long), format!("{}…", "x".repeat(40)));
    }

    #[test]
    fn displays_position() {
        let e = LoadError::at(Path::new("s.xml"), (12, 5), "boom");
        assert_eq!(e.to_string(), "s.xml:12:5: boom");
    }
}
