//! A scene file's error, located as precisely as we can: file, line, key, and a message that
//! quotes at most [`MAX_QUOTED_CHARS`] characters of a value.

use std::fmt;

/// Anything wrong with a scene file, located as precisely as we can.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub file: String,
    pub line: Option<usize>,
    pub key: Option<String>,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(key) = &self.key {
            write!(f, ": key `{}`", shorten_quotes(key))?;
        }
        write!(f, ": {}", shorten_quotes(&self.message))
    }
}

/// The most of a quoted value an error shows: a pasted 2 MB string would bury the message.
pub const MAX_QUOTED_CHARS: usize = 80;

/// `message` with every run between quotes (`"…"` or `` `…` ``) longer than
/// [`MAX_QUOTED_CHARS`] cut to that many characters, an ellipsis and its full length.
fn shorten_quotes(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(1024));
    let mut chars = message.chars();
    while let Some(c) = chars.next() {
        out.push(c);
        if c != '"' && c != '`' {
            continue;
        }
        let mut run = String::new();
        let mut closed = false;
        for d in chars.by_ref() {
            if d == c {
                closed = true;
                break;
            }
            run.push(d);
        }
        let n = run.chars().count();
        if n > MAX_QUOTED_CHARS {
            out.extend(run.chars().take(MAX_QUOTED_CHARS));
            out.push_str(&format!("… ({n} characters)"));
        } else {
            out.push_str(&run);
        }
        if closed {
            out.push(c);
        }
    }
    out
}

impl std::error::Error for SceneError {}
