//! Checks of a pipeline file's text before and around the YAML parser: its size, its flow
//! nesting, names, and serde's messages turned into ours (with a "did you mean").

use serde_yaml::Value;

use crate::pipeline::input_error::InputError;
use crate::words::suggestion;

/// Largest pipeline file read, bytes.
pub const MAX_FILE_BYTES: usize = 4 << 20;

/// Deepest flow nesting (`[`, `{`) a pipeline may have. The YAML parser refuses nesting past
/// 128 levels itself, but its scanner is quadratic in the flow depth before it gets there
/// (`{a: ` 50,000 times took 11 s); this cheap scan refuses such files at once.
const MAX_FLOW_DEPTH: usize = 1000;

/// Refuses a file too large or nested too deep to parse quickly.
pub fn check_size_and_nesting(file: &str, text: &str) -> Result<(), InputError> {
    if text.len() > MAX_FILE_BYTES {
        return Err(InputError::at(
            file,
            (0, 0),
            format!(
                "the file is {} bytes, more than the {MAX_FILE_BYTES} a pipeline may have",
                text.len()
            ),
        ));
    }
    let (mut depth, mut quote) = (0usize, None::<char>);
    for (line_index, line) in text.lines().enumerate() {
        let mut comment = false;
        for (column, c) in line.chars().enumerate() {
            match (quote, c) {
                _ if comment => {}
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '\'' | '"') => quote = Some(c),
                (None, '#') => comment = true,
                (None, '[' | '{') => {
                    depth += 1;
                    if depth > MAX_FLOW_DEPTH {
                        return Err(InputError::at(
                            file,
                            (line_index + 1, column + 1),
                            format!("nesting deeper than {MAX_FLOW_DEPTH} levels"),
                        ));
                    }
                }
                (None, ']' | '}') => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
    Ok(())
}

/// A mapping key as text.
pub fn key_text(key: &Value) -> String {
    match key {
        Value::String(s) => s.clone(),
        other => serde_yaml::to_string(other)
            .unwrap_or_default()
            .trim()
            .to_string(),
    }
}

/// Letters, digits, '-' and '_', at most 100 of them.
pub fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 100
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// The first segment of a dotted path.
pub fn first_segment(path: &str) -> &str {
    path.split(['.', '[']).next().unwrap_or("")
}

/// The field named by serde's "unknown field `x`" message.
pub fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest.split('`').next()?.to_string())
}

/// The fields serde lists after "expected one of".
fn expected_fields(message: &str) -> Option<Vec<String>> {
    let list = message.split_once("expected one of ")?.1;
    Some(
        list.split(", ")
            .map(|f| f.trim_matches('`').to_string())
            .collect(),
    )
}

/// Serde's message with a "did you mean" for unknown fields: among `fields`, or, without
/// them (a nested struct's field), among those serde lists.
pub fn with_suggestion(message: &str, fields: Option<&[&str]>) -> String {
    match unknown_field(message) {
        Some(field) => {
            let listed = expected_fields(message).unwrap_or_default();
            let candidates: Vec<&str> = match fields {
                Some(f) => f.to_vec(),
                None => listed.iter().map(String::as_str).collect(),
            };
            let hint = suggestion(&field, candidates.iter().copied());
            format!(
                "unknown field '{field}'{hint} (fields: {})",
                candidates.join(", ")
            )
        }
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_fields_get_the_closest_listed_field() {
        let m = "unknown field `countt`, expected one of `x`, `z`, `count`, `method`";
        assert_eq!(
            with_suggestion(m, None),
            "unknown field 'countt'; did you mean 'count'? (fields: x, z, count, method)"
        );
        assert_eq!(
            with_suggestion("unknown field `rowz`", Some(&["rows", "columns"])),
            "unknown field 'rowz'; did you mean 'rows'? (fields: rows, columns)"
        );
    }
}
