//! Error types shared by the loaders and the simulation.

use std::fmt;

/// A problem with something the user gave: a vehicle file, a table, an option.
///
/// It names where the problem is (file, line, key or column) and what would be valid, so a
/// user can fix it without reading the source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The file, as the user named it (or `<embedded>/name` for the built-in vehicle,
    /// or `<option>` for a command-line or API argument).
    pub file: String,
    /// 1-based line in the file, when known.
    pub line: Option<usize>,
    /// Dotted key (`engines.core_1.thrust_scale`) or table column.
    pub key: Option<String>,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl InputError {
    /// An error in `file` with no line or key yet.
    pub fn new(file: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            line: None,
            key: None,
            message: message.into(),
        }
    }

    /// Sets the line.
    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    /// Sets the key or column.
    pub fn with_key(mut self, key: impl Into<String>) -> Self {
        self.key = Some(key.into());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(key) = &self.key {
            write!(f, ": {key}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for InputError {}

/// Every problem found in one input, reported together.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputErrors(pub Vec<InputError>);

impl fmt::Display for InputErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for InputErrors {}

impl From<InputError> for InputErrors {
    fn from(e: InputError) -> Self {
        Self(vec![e])
    }
}

/// Any error of rocketsim's public API.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: every problem found.
    #[error("{0}")]
    Input(InputErrors),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The flight stopped on a guard or a numerical failure.
    #[error("{0}")]
    Run(String),
}

impl From<InputErrors> for Error {
    fn from(e: InputErrors) -> Self {
        Error::Input(e)
    }
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(e.into())
    }
}

impl Error {
    /// The input errors, if this is one.
    pub fn input_errors(&self) -> Option<&[InputError]> {
        match self {
            Error::Input(e) => Some(&e.0),
            _ => None,
        }
    }
}
