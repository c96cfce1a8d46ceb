//! Errors of file input and output.
//!
//! A design file is checked as a whole: every problem becomes a
//! [`Diagnostic`] (key, line, what kind of problem with its data, and the
//! sentence a person reads), and [`IoError::Design`] lists them all. The
//! text of a diagnostic is `line L: key: message`, so that a caller outside
//! Rust (a Python binding raising `ValueError`) can show the same words while
//! matching on [`DiagnosticKind`].

use thiserror::Error;

/// A problem found by a section checker, as plain text: the key, its line
/// and the sentence (what is wrong and the fix). Converted into a
/// [`Diagnostic`] of kind [`DiagnosticKind::Invalid`] when collected.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted key, e.g. `optics.f_number`.
    pub key: String,
    /// 1-based line in the design file, when known.
    pub line: Option<usize>,
    /// What is wrong, with the value found and the accepted range or fix.
    pub message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write_located(f, self.line, &self.key, &self.message)
    }
}

fn write_located(
    f: &mut std::fmt::Formatter<'_>,
    line: Option<usize>,
    key: &str,
    message: &str,
) -> std::fmt::Result {
    match line {
        Some(l) => write!(f, "line {l}: {key}: {message}"),
        None => write!(f, "{key}: {message}"),
    }
}

/// What kind of problem a [`Diagnostic`] reports, with its data.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DiagnosticKind {
    /// The file is not TOML (or not the expected shape at all).
    Syntax,
    /// A key its section does not have.
    UnknownKey {
        /// The key as written (last segment).
        name: String,
        /// The closest key of the section, when one is close
        /// (edit distance ≤ 2, or one is a prefix of the other).
        suggestion: Option<String>,
        /// Every key the section accepts.
        known: Vec<String>,
    },
    /// A value of the wrong TOML type (string for a number, …).
    WrongType {
        /// What was found and what was expected, in the parser's words.
        reason: String,
    },
    /// A required key or section is absent.
    Missing {
        /// What to add.
        fix: String,
    },
    /// A number outside its accepted range.
    OutOfRange {
        /// The value as written.
        value: String,
        /// The accepted range, in words or as an interval.
        accepted: String,
    },
    /// A value of the right type that is not accepted (an unknown name, an
    /// unreadable file, two keys that exclude each other); the message says why.
    Invalid,
}

/// One problem of a design file: where, what kind (with its data) and the
/// sentence shown to the user.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Dotted key, e.g. `optics.f_number` or `pupil.phase[0].kind`.
    pub key: String,
    /// 1-based line in the design file, when known.
    pub line: Option<usize>,
    /// The kind of problem and its data.
    pub kind: DiagnosticKind,
    /// What is wrong and the fix (the text after `key: `).
    pub message: String,
}

impl Diagnostic {
    /// A diagnostic of `kind` with its sentence.
    pub fn new(
        key: impl Into<String>,
        line: Option<usize>,
        kind: DiagnosticKind,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic {
            key: key.into(),
            line,
            kind,
            message: message.into(),
        }
    }

    /// An unknown key `section.name`, with the closest known key suggested.
    pub fn unknown_key(section: &str, name: &str, line: usize, known: &[&str]) -> Self {
        let suggestion = crate::schema::suggest(name, known).map(str::to_string);
        let place = if section.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in [{section}]")
        };
        let message = match &suggestion {
            Some(s) => format!("unknown key `{name}` {place}; did you mean `{s}`?"),
            None => format!(
                "unknown key `{name}` {place}; the accepted keys are {}",
                known.join(", ")
            ),
        };
        let key = if section.is_empty() {
            name.to_string()
        } else {
            format!("{section}.{name}")
        };
        Diagnostic::new(
            key,
            Some(line),
            DiagnosticKind::UnknownKey {
                name: name.into(),
                suggestion,
                known: known.iter().map(|k| k.to_string()).collect(),
            },
            message,
        )
    }

    /// A number out of its range; `message` is the full sentence.
    pub fn out_of_range(
        key: impl Into<String>,
        line: Option<usize>,
        value: impl std::fmt::Display,
        accepted: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic::new(
            key,
            line,
            DiagnosticKind::OutOfRange {
                value: value.to_string(),
                accepted: accepted.into(),
            },
            message,
        )
    }

    /// A required key that is absent; `fix` says what to add.
    pub fn missing(key: impl Into<String>, line: Option<usize>, fix: impl Into<String>) -> Self {
        let fix = fix.into();
        Diagnostic::new(key, line, DiagnosticKind::Missing { fix: fix.clone() }, fix)
    }

    /// A value that is not accepted; `message` says why and the fix.
    pub fn invalid(
        key: impl Into<String>,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic::new(key, line, DiagnosticKind::Invalid, message)
    }

    /// The suggested key of an [`DiagnosticKind::UnknownKey`], if any.
    pub fn suggestion(&self) -> Option<&str> {
        match &self.kind {
            DiagnosticKind::UnknownKey { suggestion, .. } => suggestion.as_deref(),
            _ => None,
        }
    }
}

impl From<Problem> for Diagnostic {
    fn from(p: Problem) -> Self {
        Diagnostic::invalid(p.key, p.line, p.message)
    }
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write_located(f, self.line, &self.key, &self.message)
    }
}

/// An error reading or writing a file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IoError {
    /// The design file has problems (all of them are listed).
    #[error("{path}: {} problem(s):\n{}", problems.len(), problems.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
    Design {
        /// The design file.
        path: String,
        /// Every problem found, in the order of the file's lines.
        problems: Vec<Diagnostic>,
    },
    /// A file could not be read or decoded.
    #[error("cannot read {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {reason}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A stale output of an earlier run could not be removed.
    #[error("cannot remove the stale {path}: {reason}")]
    Remove {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// An input named by a flag (a file, or the flag's own text) that is
    /// read but refused: a missing column, a count that does not match, a
    /// value out of range. The message names the flag, the value and the fix.
    #[error("{message}")]
    Input {
        /// The flag or argument, as the user wrote it (`--shifts`, `FRAMES`).
        field: String,
        /// The value refused (a path, a cell, the flag's text).
        value: String,
        /// The full sentence: the flag, the value and the fix.
        message: String,
    },
    /// An error of reading one input, with what was being read in front
    /// (`--flat-field: the gain map: cannot read …`). The cause is part of
    /// the text, so printing the error alone shows everything.
    #[error("{what}: {cause}")]
    While {
        /// What was being read, e.g. `--truth scene.png`.
        what: String,
        /// The error met.
        cause: Box<IoError>,
    },
}

impl IoError {
    /// Shorthand for [`IoError::Input`].
    pub fn input(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        message: impl Into<String>,
    ) -> Self {
        IoError::Input {
            field: field.into(),
            value: value.to_string(),
            message: message.into(),
        }
    }

    /// This error with `what` was being read in front (see [`IoError::While`]).
    pub fn while_reading(self, what: impl Into<String>) -> Self {
        IoError::While {
            what: what.into(),
            cause: Box::new(self),
        }
    }
}

/// A number as the errors print it: plainly between 1e-4 and 1e15 (and 0),
/// in exponent form outside, so that `1e-300` is not three hundred zeros.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}
