//! Checks of a pipeline file's text before and around the YAML parser: its size, its flow
//! nesting, names, and serde's messages turned into ours (with a "did you mean").

use serde_yaml::Value;

use crate::pipeline::input_error::InputError;
use crate::words::suggestion;

/// Largest pipeline file read, bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// Deepest flow nesting (`[`, `{`) a pipeline may have. The YAML parser refuses nesting past
/// 128 levels itself, but its scanner is quadratic in the flow depth before it gets there
/// (`{a: ` 50,000 times took 11 s); this cheap scan refuses such files at once.
const MAX_FLOW_DEPTH: usize = 1000;

/// Most YAML nodes a pipeline may expand to, aliases expanded: a 10,000-stage pipeline has
/// about 100,000; one anchor of 1,000 items aliased 100,000 times (1e8 nodes, 12.6 s and
/// 7.2 GB before the parser's own repetition limit) is refused after this many.
pub const MAX_NODES: usize = 500_000;

/// Counts the nodes of a YAML document as the parser hands them over (aliases replayed),
/// failing as soon as there are more than [`MAX_NODES`]: the document is walked once,
/// nothing is kept.
struct NodeBudget;

struct Counter<'a>(&'a std::cell::Cell<usize>);

impl<'de> serde::de::DeserializeSeed<'de> for Counter<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Counter<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any YAML node")
    }
    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_i128<E>(self, _: i128) -> Result<(), E> {
        Ok(())
    }
    fn visit_u128<E>(self, _: u128) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_none<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_some<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        self.count::<D::Error>()?;
        d.deserialize_any(self)
    }
    fn visit_newtype_struct<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        self.count::<D::Error>()?;
        d.deserialize_any(self)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while seq.next_element_seed(Counter(self.0))?.is_some() {
            self.count::<A::Error>()?;
        }
        Ok(())
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        while map.next_key_seed(Counter(self.0))?.is_some() {
            map.next_value_seed(Counter(self.0))?;
            self.count::<A::Error>()?;
            self.count::<A::Error>()?;
        }
        Ok(())
    }
    fn visit_enum<A: serde::de::EnumAccess<'de>>(self, data: A) -> Result<(), A::Error> {
        use serde::de::VariantAccess;
        let ((), variant) = data.variant_seed(Counter(self.0))?;
        self.count::<A::Error>()?;
        variant.newtype_variant_seed(Counter(self.0))
    }
}

impl Counter<'_> {
    fn count<E: serde::de::Error>(&self) -> Result<(), E> {
        let n = self.0.get() + 1;
        self.0.set(n);
        if n > MAX_NODES {
            Err(E::custom(format!(
                "the file expands to more than {MAX_NODES} YAML nodes (aliases counted as \
                 often as they are used); a pipeline has far fewer"
            )))
        } else {
            Ok(())
        }
    }
}

impl NodeBudget {
    /// Walks `text` once, refusing it past [`MAX_NODES`] nodes.
    fn check(text: &str) -> Result<(), serde_yaml::Error> {
        let n = std::cell::Cell::new(0);
        serde::de::DeserializeSeed::deserialize(
            Counter(&n),
            serde_yaml::Deserializer::from_str(text),
        )
    }
}

/// Refuses a document that expands to more than [`MAX_NODES`] nodes, before it is built.
pub fn check_node_budget(file: &str, text: &str) -> Result<(), InputError> {
    NodeBudget::check(text).map_err(|e| {
        let position = e
            .location()
            .map(|l| (l.line(), l.column()))
            .unwrap_or((0, 0));
        let message = e.to_string();
        if message.contains("YAML nodes") {
            InputError::at(file, position, message)
        } else {
            InputError::at(file, position, format!("not valid YAML: {message}"))
        }
    })
}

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
