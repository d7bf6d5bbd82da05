//! Finding where a key stands in a pipeline file, so that errors found after parsing (an
//! unknown field, a wrong type, a value out of range) still name the line and the column.
//!
//! It reads block-style YAML, the style pipeline files are written in. For a path it cannot
//! follow to the end (a flow mapping, a list) it returns the deepest key it found.

/// The 1-based (line, column) of the key at `path`, or of its deepest enclosing key found.
pub fn key_position(text: &str, path: &[&str]) -> Option<(usize, usize)> {
    let mut stack: Vec<(usize, String)> = Vec::new();
    let mut best: Option<(usize, (usize, usize))> = None;
    for (number, raw) in text.lines().enumerate() {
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
        let depth = stack.len();
        if depth <= path.len() && stack.iter().zip(path).all(|((_, k), p)| k == p) {
            let position = (number + 1, indent + 1);
            if best.is_none_or(|(d, _)| depth > d) {
                best = Some((depth, position));
            }
            if depth == path.len() {
                return Some(position);
            }
        }
    }
    best.map(|(_, p)| p)
}

/// The key of a `key: value` or `key:` line, unquoted.
fn leading_key(content: &str) -> Option<String> {
    let content = content.strip_prefix("- ").unwrap_or(content);
    let (key, _) = split_key(content)?;
    let key = key.trim();
    let key = key
        .strip_prefix('"')
        .and_then(|k| k.strip_suffix('"'))
        .or_else(|| key.strip_prefix('\'').and_then(|k| k.strip_suffix('\'')))
        .unwrap_or(key);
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
            key_position(TEXT, &["stages", "fault", "rows"]),
            Some((6, 5))
        );
        assert_eq!(
            key_position(TEXT, &["stages", "crust", "rows"]),
            Some((9, 5))
        );
        assert_eq!(key_position(TEXT, &["pipeline"]), Some((1, 1)));
    }

    #[test]
    fn falls_back_to_the_deepest_key_found() {
        assert_eq!(
            key_position(TEXT, &["stages", "crust", "missing"]),
            Some((7, 3))
        );
        assert_eq!(key_position(TEXT, &["nowhere"]), None);
    }
}
