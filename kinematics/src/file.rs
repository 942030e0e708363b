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

/// A file's name (as errors show it) and its text. Only a regular file is
/// read (a FIFO or a device would block or never end); text that is not
/// UTF-8 is refused at the line and column of its first bad byte.
pub fn read_text(path: &Path) -> Result<(String, String), FileError> {
    let file = path.display().to_string();
    let refuse = |location: Option<Location>, reason: String| FileError {
        file: file.clone(),
        key: None,
        location,
        reason,
    };
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => {
            return Err(refuse(
                None,
                "cannot read: not a regular file (a folder, a pipe or a device)".into(),
            ));
        }
        Ok(_) => {}
        Err(e) => return Err(refuse(None, format!("cannot read: {e}"))),
    }
    let bytes = std::fs::read(path).map_err(|e| refuse(None, format!("cannot read: {e}")))?;
    match String::from_utf8(bytes) {
        Ok(text) => Ok((file, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let valid = String::from_utf8_lossy(&e.as_bytes()[..at]).into_owned();
            Err(refuse(
                Some(Location::of_byte(&valid, at)),
                format!(
                    "not UTF-8 text: byte {} (counted from 1) is not valid UTF-8",
                    at + 1
                ),
            ))
        }
    }
}

/// Deserialise a fixed-length array of numbers, refusing an array of any
/// other length in either direction (serde's own `[f64; N]` takes the first
/// `N` and, in TOML, drops the rest unread). Use as
/// `#[serde(deserialize_with = "kinematics::file::exact")]`.
pub fn exact<'de, D, const N: usize>(deserializer: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    struct Exact<const N: usize>;
    impl<'de, const N: usize> serde::de::Visitor<'de> for Exact<N> {
        type Value = [f64; N];
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "an array of {N} numbers")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            let mut out = [0.0; N];
            for (i, slot) in out.iter_mut().enumerate() {
                *slot = seq
                    .next_element()?
                    .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
            }
            let mut len = N;
            while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                len += 1;
            }
            if len != N {
                return Err(serde::de::Error::invalid_length(len, &self));
            }
            Ok(out)
        }
    }
    deserializer.deserialize_seq(Exact::<N>)
}

/// Deserialise TOML `text` (from `file`) into `T`, an error naming the key
/// path the deserializer was at.
pub fn from_toml<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, FileError> {
    let syntax = |e: toml::de::Error| {
        let message = e.message().trim_end();
        let at = e.span().map(|s| s.start);
        let stopped = at.map(|a| Location::of_byte(text, a));
        match at.and_then(|a| syntax_fault(text, a)) {
            // the parser stops where it notices, often the next line: name
            // the key whose value it was reading, and point at that key
            Some((key, location)) => FileError {
                file: file.to_string(),
                key: Some(key),
                location: Some(location),
                reason: match stopped.filter(|s| s.line != location.line) {
                    Some(s) => format!(
                        "not valid TOML: {message} (the parser stopped at line {}, column {})",
                        s.line, s.column
                    ),
                    None => format!("not valid TOML: {message}"),
                },
            },
            None => FileError {
                file: file.to_string(),
                key: None,
                location: stopped,
                reason: format!("not valid TOML: {message}"),
            },
        }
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

/// The key whose value holds a syntax error the parser noticed at byte
/// `at` of `text`, dotted with its table (`controller.k_v`), and where that
/// key is: the last `key =` at or before the error (before its line when the
/// error is at the start of one: the parser noticed a missing `]` or `,` at
/// the next statement). None where a table header or the start of the file
/// comes first, or the text is not line-structured TOML.
pub fn syntax_fault(text: &str, at: usize) -> Option<(String, Location)> {
    let at = at.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let at_line_start = text[line_start..at].trim().is_empty();
    let search_end = if at_line_start {
        line_start
    } else {
        text[at..].find('\n').map_or(text.len(), |i| at + i)
    };
    let mut key: Option<(String, usize)> = None;
    let mut lines = Vec::new();
    let mut start = 0;
    for line in text[..search_end].split('\n') {
        lines.push((start, line));
        start += line.len() + 1;
    }
    for &(line_offset, line) in lines.iter().rev() {
        let trimmed = line.trim_start();
        if key.is_none() {
            if trimmed.starts_with('[') {
                return None;
            }
            if let Some(name) = assigned_key(trimmed) {
                key = Some((name, line_offset + (line.len() - trimmed.len())));
            }
        } else if trimmed.starts_with('[') {
            // the table the key is in
            let table = trimmed.trim_start_matches('[').split(']').next()?.trim();
            let (name, byte) = key?;
            return Some((format!("{table}.{name}"), Location::of_byte(text, byte)));
        }
    }
    key.map(|(name, byte)| (name, Location::of_byte(text, byte)))
}

/// `name` of a line `name = ...` (a bare or dotted key), if it is one.
fn assigned_key(line: &str) -> Option<String> {
    let (name, _) = line.split_once('=')?;
    let name = name.trim();
    let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.';
    (!name.is_empty() && name.chars().all(bare)).then(|| name.to_string())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The parser notices an unclosed array at the next key, and a second
    /// value on the key's own line: both are the key `wheels`'s fault, and
    /// the error points at that key's line.
    #[test]
    fn a_syntax_error_names_the_key_whose_value_is_broken() {
        let text = "# robot\nwheels = [9\n# comment\n\nlink_length = 0.09\n";
        let e = from_toml::<toml::Table>(text, "r.toml").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("wheels"));
        assert_eq!(e.location, Some(Location { line: 2, column: 1 }));
        assert!(e.reason.contains("the parser stopped at line 5"), "{e}");
        let e = from_toml::<toml::Table>("wheels = 9 9\n", "r.toml").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("wheels"));
        assert_eq!(e.location, Some(Location { line: 1, column: 1 }));
        // in a table, the key is dotted; a multi-line array names its key
        let text = "[controller]\nk_v = 3.0\nk_c = [1.0,\n  1.0 1.0]\n";
        let e = from_toml::<toml::Table>(text, "s.toml").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("controller.k_c"), "{e}");
        // a broken table header is no key's
        let e = from_toml::<toml::Table>("a = 1\n[controller\n", "s.toml").unwrap_err();
        assert_eq!(e.key, None, "{e}");
    }
}
