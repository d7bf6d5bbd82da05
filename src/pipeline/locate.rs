//! Finding where a key stands in a pipeline file, so that errors found after parsing (an
//! unknown field, a wrong type, a value out of range) and rerun reasons name its line and
//! column.
//!
//! It reads block-style YAML line by line, and follows a path on into flow mappings
//! (`fault: {kind: lattice, rows: 5}`), over several lines if need be. For a path it cannot
//! follow to the end (a list, a key that is not there) it returns the deepest key it found.
//!
//! The block keys are indexed once ([`KeyIndex::new`], one pass over the text), so that
//! looking up every field of every stage costs time linear in the file, not quadratic in
//! its stages (10,000 stages took 64 s with a scan per lookup).

use std::collections::HashMap;

/// A pipeline file's text with its block keys indexed by path.
pub struct KeyIndex<'a> {
    /// The text.
    pub text: &'a str,
    /// The byte offset of the first block key at each path (segments joined by '\u{1f}').
    keys: HashMap<String, usize>,
    /// The byte offset at which each line starts.
    line_starts: Vec<usize>,
}

const SEPARATOR: char = '\u{1f}';

impl<'a> KeyIndex<'a> {
    /// Indexes `text` in one pass.
    pub fn new(text: &'a str) -> KeyIndex<'a> {
        let mut keys = HashMap::new();
        let mut line_starts = vec![0];
        let mut stack: Vec<(usize, String)> = Vec::new();
        let mut path = String::new();
        let mut line_start = 0;
        for raw in text.split_inclusive('\n') {
            let start = line_start;
            line_start += raw.len();
            line_starts.push(line_start);
            let raw = raw.trim_end_matches(['\n', '\r']);
            let content = raw.trim_start_matches(' ');
            if content.is_empty() || content.starts_with('#') || content.starts_with("---") {
                continue;
            }
            let indent = raw.len() - content.len();
            let Some(key) = leading_key(content) else {
                continue;
            };
            while stack.last().is_some_and(|(i, _)| *i >= indent) {
                stack.pop();
            }
            stack.push((indent, key));
            path.clear();
            for (k, (_, segment)) in stack.iter().enumerate() {
                if k > 0 {
                    path.push(SEPARATOR);
                }
                path.push_str(segment);
            }
            let dash = if content.starts_with("- ") { 2 } else { 0 };
            keys.entry(path.clone()).or_insert(start + indent + dash);
        }
        KeyIndex {
            text,
            keys,
            line_starts,
        }
    }

    /// The 1-based (line, column) of the byte `offset`.
    fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        let start = self.line_starts[line - 1];
        let column = self.text[start..offset].chars().count() + 1;
        (line, column)
    }

    /// The deepest key of `path` found in block style: how many segments and its offset.
    fn block_key(&self, path: &[&str]) -> Option<(usize, usize)> {
        (1..=path.len()).rev().find_map(|depth| {
            let joined = path[..depth].join(&SEPARATOR.to_string());
            self.keys.get(&joined).map(|&offset| (depth, offset))
        })
    }
}

/// The 1-based (line, column) of the key at `path`, or of its deepest enclosing key found.
pub fn key_position(index: &KeyIndex, path: &[&str]) -> Option<(usize, usize)> {
    let (depth, offset) = index.block_key(path)?;
    let offset = if depth < path.len() {
        flow_key(index.text, value_start(index.text, offset), &path[depth..]).unwrap_or(offset)
    } else {
        offset
    };
    Some(index.line_column(offset))
}

/// The byte offset just after the `:` of the key at `offset`.
fn value_start(text: &str, offset: usize) -> usize {
    let rest = &text[offset..];
    let bytes = rest.as_bytes();
    let mut quote = None;
    for (i, &b) in bytes.iter().enumerate() {
        match (quote, b) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, b'\'' | b'"') => quote = Some(b),
            (None, b':') => return offset + i + 1,
            (None, b'\n') => break,
            _ => {}
        }
    }
    offset
}

/// In the flow mapping that starts at `from` (after spaces, line breaks and comments), the
/// byte offset of the key at `path`, or of the deepest one found.
fn flow_key(text: &str, from: usize, path: &[&str]) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut i = from;
    loop {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == b'#' {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        break;
    }
    if bytes.get(i) != Some(&b'{') {
        return None;
    }
    let (mut depth, mut quote, mut key_start) = (0usize, None::<u8>, None::<usize>);
    while i < bytes.len() {
        let b = bytes[i];
        match (quote, b) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, b'\'' | b'"') => quote = Some(b),
            (None, b'{' | b'[') => {
                depth += 1;
                key_start = (b == b'{' && depth == 1).then_some(i + 1);
            }
            (None, b'}' | b']') => {
                if depth <= 1 {
                    return None;
                }
                depth -= 1;
            }
            (None, b',') if depth == 1 => key_start = Some(i + 1),
            (None, b':') if depth == 1 => {
                if let Some(s) = key_start.take() {
                    let raw = &text[s..i];
                    let key = unquote(raw.trim());
                    if key == path[0] {
                        let at = s + (raw.len() - raw.trim_start().len());
                        if path.len() == 1 {
                            return Some(at);
                        }
                        return Some(flow_key(text, i + 1, &path[1..]).unwrap_or(at));
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    None
}

fn unquote(key: &str) -> &str {
    key.strip_prefix('"')
        .and_then(|k| k.strip_suffix('"'))
        .or_else(|| key.strip_prefix('\'').and_then(|k| k.strip_suffix('\'')))
        .unwrap_or(key)
}

/// The key of a `key: value` or `key:` line, unquoted.
fn leading_key(content: &str) -> Option<String> {
    let content = content.strip_prefix("- ").unwrap_or(content);
    let (key, _) = split_key(content)?;
    let key = unquote(key.trim());
    (!key.is_empty()).then(|| key.to_string())
}

fn split_key(content: &str) -> Option<(&str, &str)> {
    let bytes = content.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b':' if bytes.get(i + 1).is_none_or(|c| *c == b' ' || *c == b'\t') => {
                return Some((&content[..i], &content[i + 1..]));
            }
            b'#' | b'{' | b'[' if i == 0 => return None,
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "pipeline: demo\nstages:\n  # a comment\n  fault:\n    kind: lattice\n    rows: 5\n  crust:\n    kind: packing\n    rows: 7\n";

    #[test]
    fn finds_nested_keys() {
        assert_eq!(
            key_position(&KeyIndex::new(TEXT), &["stages", "fault", "rows"]),
            Some((6, 5))
        );
        assert_eq!(
            key_position(&KeyIndex::new(TEXT), &["stages", "crust", "rows"]),
            Some((9, 5))
        );
        assert_eq!(
            key_position(&KeyIndex::new(TEXT), &["pipeline"]),
            Some((1, 1))
        );
    }

    #[test]
    fn falls_back_to_the_deepest_key_found() {
        assert_eq!(
            key_position(&KeyIndex::new(TEXT), &["stages", "crust", "missing"]),
            Some((7, 3))
        );
        assert_eq!(key_position(&KeyIndex::new(TEXT), &["nowhere"]), None);
    }

    #[test]
    fn follows_the_path_into_flow_mappings() {
        let text = "materials:\n  rock: {preset: paper-table-6-1, beta: 1.0}\nstages:\n  fault: {kind: lattice, material: {preset: x,\n      'C': 5}, rows: 5}\n  cut:\n    incite: {x: 0, z: 0, count: 3}\n";
        assert_eq!(
            key_position(&KeyIndex::new(text), &["materials", "rock", "beta"]),
            Some((2, 35))
        );
        assert_eq!(
            key_position(&KeyIndex::new(text), &["stages", "fault", "rows"]),
            Some((5, 16))
        );
        assert_eq!(
            key_position(&KeyIndex::new(text), &["stages", "fault", "material", "C"]),
            Some((5, 7))
        );
        assert_eq!(
            key_position(&KeyIndex::new(text), &["stages", "cut", "incite", "count"]),
            Some((7, 26))
        );
        // not there: the deepest key found
        assert_eq!(
            key_position(&KeyIndex::new(text), &["stages", "fault", "radius"]),
            Some((4, 3))
        );
    }
}
