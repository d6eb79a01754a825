//! Where in a scene's text a key or an error is: the line of a dotted key such as
//! `gem.0.material.n` (counting `[[gem]]` entries), and the line and key of a byte offset that
//! the TOML parser or serde reports. Keys carry the array indices the validation uses, so an
//! error names the same key however it was found.

use std::collections::HashMap;

/// One line of a scene's text: where it starts, its trimmed text, and the table it opens or
/// sits in, with array indices (`gem.0.material` after the first `[[gem]]`).
struct Line<'a> {
    number: usize,
    start: usize,
    len: usize,
    text: &'a str,
    table: Vec<String>,
    is_header: bool,
}

fn walk(source: &str) -> Vec<Line<'_>> {
    let mut table: Vec<String> = Vec::new();
    let mut counts: HashMap<String, usize> = HashMap::new();
    let mut start = 0;
    let mut out = Vec::new();
    for (i, raw) in source.split_inclusive('\n').enumerate() {
        let text = raw.trim();
        let mut is_header = true;
        if let Some(h) = text
            .strip_prefix("[[")
            .map(|r| r.split("]]").next().unwrap_or(r))
        {
            let name = h.trim().replace([' ', '"'], "");
            let n = counts.entry(name.clone()).or_insert(0);
            table = name.split('.').map(str::to_string).collect();
            table.push(n.to_string());
            *n += 1;
        } else if let Some(h) = table_header(text) {
            // A sub-table of an array entry (`[gem.material]` after `[[gem]]`).
            let segs: Vec<String> = h.split('.').map(str::to_string).collect();
            table = insert_indices(&segs, &counts);
        } else {
            is_header = false;
        }
        out.push(Line {
            number: i + 1,
            start,
            len: raw.len(),
            text,
            table: table.clone(),
            is_header,
        });
        start += raw.len();
    }
    out
}

/// Line (1-based) and dotted key of what contains the byte range `span` that the parser or
/// serde reported with `message`: the key assigned on that line (or its partial name, on a
/// line cut short), else the table it opens or sits in; a missing field is named inside its
/// table (at the top level when the span is the whole document).
pub(super) fn locate_span(
    source: &str,
    span: std::ops::Range<usize>,
    message: &str,
) -> (Option<usize>, Option<String>) {
    let lines = walk(source);
    let Some(l) = lines
        .iter()
        .find(|l| span.start < l.start + l.len)
        .or(lines.last())
    else {
        return (Some(1), quoted_name(message));
    };
    let table = l.table.join(".");
    if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or_default();
        let whole_document = span.start == 0 && span.end >= source.trim_end().len();
        let key = if whole_document || table.is_empty() {
            field.to_string()
        } else {
            join(&table, field)
        };
        return (Some(l.number), Some(key));
    }
    if l.text.starts_with('#') {
        return (Some(l.number), None);
    }
    let key = if l.is_header {
        Some(table)
    } else {
        assignment_key(l.text)
            .or_else(|| bare_key(l.text))
            .map(|k| join(&table, &k))
            .or_else(|| (!table.is_empty()).then_some(table))
    };
    (Some(l.number), key)
}

/// The first line that assigns `name` (the last segment of a key) or opens a table of that name.
pub(super) fn find_key_line(source: &str, name: &str) -> Option<usize> {
    let leaf = name.rsplit('.').next().unwrap_or(name);
    source
        .lines()
        .position(|l| {
            let t = l.trim();
            assignment_key(t).is_some_and(|k| k.rsplit('.').next() == Some(leaf))
                || table_header(t).is_some_and(|h| h.rsplit('.').next() == Some(leaf))
        })
        .map(|i| i + 1)
}

/// Finds the line of a dotted path such as `gem.0.material.n`, counting `[[gem]]` entries.
pub(super) fn find_path_line(source: &str, path: &str) -> Option<usize> {
    let want: Vec<String> = path.split('.').map(str::to_string).collect();
    let mut best = None;
    for l in walk(source) {
        let full = if l.is_header {
            l.table
        } else if let Some(k) = assignment_key(l.text) {
            let mut full = l.table;
            full.extend(k.split('.').map(str::to_string));
            if full == want {
                return Some(l.number);
            }
            full
        } else {
            continue;
        };
        if want.starts_with(&full) && best.is_none_or(|(_, len)| full.len() > len) {
            best = Some((l.number, full.len()));
        }
    }
    best.map(|(l, _)| l)
}

/// The name at the start of a line that has no `=` (a line cut short: `height_m`).
fn bare_key(line: &str) -> Option<String> {
    if line.starts_with('#') || line.starts_with('[') {
        return None;
    }
    let k: String = line
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
        .collect();
    (!k.is_empty()).then_some(k)
}

fn insert_indices(segs: &[String], counts: &HashMap<String, usize>) -> Vec<String> {
    let mut out = Vec::new();
    for (i, s) in segs.iter().enumerate() {
        out.push(s.clone());
        let prefix = segs[..=i].join(".");
        if let Some(n) = counts.get(&prefix) {
            out.push(n.saturating_sub(1).to_string());
        }
    }
    out
}

fn table_header(line: &str) -> Option<String> {
    let inner = line
        .strip_prefix("[[")
        .and_then(|r| r.split("]]").next())
        .or_else(|| line.strip_prefix('[').and_then(|r| r.split(']').next()))?;
    Some(inner.trim().replace([' ', '"'], ""))
}

fn assignment_key(line: &str) -> Option<String> {
    if line.starts_with('#') || line.starts_with('[') {
        return None;
    }
    let (k, _) = line.split_once('=')?;
    let k = k.trim().replace([' ', '"'], "");
    (!k.is_empty()).then_some(k)
}

fn join(header: &str, key: &str) -> String {
    if header.is_empty() {
        key.to_string()
    } else {
        format!("{header}.{key}")
    }
}

/// The first name quoted with backticks in a serde message (`unknown field `x``).
pub(super) fn quoted_name(message: &str) -> Option<String> {
    let start = message.find('`')? + 1;
    let len = message[start..].find('`')?;
    Some(message[start..start + len].to_string())
}
