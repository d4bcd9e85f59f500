//! The core's error type. User input never panics: every problem becomes an [`Error`] that
//! names the file, the element and what was expected (pbrt-v4's `FileLoc` errors).

use std::fmt;
use std::path::PathBuf;

/// Where in a scene description a problem was found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneLocation {
    /// The scene file, if the scene came from a file.
    pub file: Option<PathBuf>,
    /// 1-based line in that file, where known (XML).
    pub line: Option<u32>,
    /// The element path, e.g. `shape "sphere1" > bsdf > reflectance`.
    pub element: String,
}

impl fmt::Display for SceneLocation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{l}", p.display())?,
            (Some(p), None) => write!(f, "{}", p.display())?,
            (None, _) => write!(f, "<scene dict>")?,
        }
        if !self.element.is_empty() {
            write!(f, " ({})", self.element)?;
        }
        Ok(())
    }
}

/// Everything that can go wrong in the core.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A malformed or invalid scene description.
    #[error("{location}: {message}")]
    Scene {
        /// Where.
        location: SceneLocation,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Invalid render options (resolution, sample count, thread count).
    #[error("{0}")]
    Options(String),
}

impl Error {
    /// A scene error at `element` of `file`.
    pub fn scene(
        file: Option<&std::path::Path>,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::Scene {
            location: SceneLocation {
                file: file.map(PathBuf::from),
                line: None,
                element: element.into(),
            },
            message: message.into(),
        }
    }
}

/// Result alias.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Levenshtein distance, for "did you mean" suggestions.
#[must_use]
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The candidate closest to `word`, if reasonably close.
#[must_use]
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}
