//! Configuration files: reading them, and the one error type every file the
//! project reads reports with (which file, which key, where, and why).

use serde::de::DeserializeOwned;
use std::fmt;
use std::path::Path;

/// Where in a file: 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

impl Location {
    /// The location of byte `at` in `text`.
    pub fn of_byte(text: &str, at: usize) -> Location {
        let before = text.get(..at).unwrap_or(text);
        Location {
            line: before.matches('\n').count() + 1,
            column: before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
        }
    }
}

/// A file that cannot be used: `FILE: field `KEY`: reason (line L, column C)`.
/// `key` is the dotted path of the value at fault (`controller.k_v`), none
/// when the whole file is (it cannot be read, or it is not valid syntax).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct FileError {
    pub file: String,
    pub key: Option<String>,
    pub location: Option<Location>,
    pub reason: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.file)?;
        if let Some(key) = &self.key {
            write!(f, "field `{key}`: ")?;
        }
        write!(f, "{}", self.reason)?;
        if let Some(l) = self.location {
            write!(f, " (line {}, column {})", l.line, l.column)?;
        }
        Ok(())
    }
}

impl FileError {
    /// The value at `key` of TOML `text` is wrong for `reason`; the error
    /// points at the key's line.
    pub fn at_key(file: &str, text: &str, key: &str, reason: String) -> FileError {
        FileError {
            file: file.to_string(),
            key: Some(key.to_string()),
            location: toml_key_location(text, key),
            reason,
        }
    }

    /// The same error with `hint` added to its reason.
    pub fn with_hint(mut self, hint: &str) -> FileError {
        self.reason.push_str(hint);
        self
    }
}

/// A file's name (as errors show it) and its text.
pub fn read_text(path: &Path) -> Result<(String, String), FileError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((file, text)),
        Err(e) => Err(FileError {
            file,
            key: None,
            location: None,
            reason: format!("cannot read: {e}"),
        }),
    }
}

/// Deserialise TOML `text` (from `file`) into `T`, an error naming the key
/// path the deserializer was at.
pub fn from_toml<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, FileError> {
    let syntax = |e: toml::de::Error| FileError {
        file: file.to_string(),
        key: None,
        location: e.span().map(|s| Location::of_byte(text, s.start)),
        reason: format!("not valid TOML: {}", e.message().trim_end()),
    };
    let deserializer = toml::Deserializer::parse(text).map_err(syntax)?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let message = e.inner().message().trim_end().to_string();
        let key = key_path(&e.path().to_string(), &message);
        let location = e
            .inner()
            .span()
            .map(|s| Location::of_byte(text, s.start))
            .or_else(|| key.as_deref().and_then(|k| toml_key_location(text, k)));
        FileError {
            file: file.to_string(),
            key,
            location,
            reason: message,
        }
    })
}

/// The key at fault from the deserializer's path and message: a missing
/// field is reported at the table that lacks it, and named in the message.
pub fn key_path(path: &str, message: &str) -> Option<String> {
    let table = (path != "." && !path.is_empty()).then(|| path.to_string());
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next());
    match (table, missing) {
        (Some(t), Some(m)) => Some(format!("{t}.{m}")),
        (None, Some(m)) => Some(m.to_string()),
        (t, None) => t,
    }
}

/// Where dotted `key` of TOML `text` is written (its last segment's key),
/// if it is.
pub fn toml_key_location(text: &str, key: &str) -> Option<Location> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let mut segments = key.split('.').peekable();
    while let Some(segment) = segments.next() {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref() == segment)?;
        if segments.peek().is_none() {
            return Some(Location::of_byte(text, k.span().start));
        }
        table = match v.get_ref() {
            toml::de::DeValue::Table(t) => t,
            _ => return None,
        };
    }
    None
}
