//! Bad input: a message that names the file, line and column, the stage and the field, and
//! what to do. Every bad pipeline ends in one of these (exit code 2), never in a panic.

use std::fmt;

/// An error in a pipeline file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// The pipeline file as the user named it.
    pub file: String,
    /// 1-based line, 0 when unknown.
    pub line: usize,
    /// 1-based column, 0 when unknown.
    pub column: usize,
    /// The stage, when the error is inside one.
    pub stage: Option<String>,
    /// The field (dotted path inside the stage or the top level), when known.
    pub field: Option<String>,
    /// What is wrong and what to do.
    pub message: String,
}

impl InputError {
    /// An error at a position.
    pub fn at(file: &str, (line, column): (usize, usize), message: impl Into<String>) -> Self {
        InputError {
            file: file.to_string(),
            line,
            column,
            stage: None,
            field: None,
            message: message.into(),
        }
    }

    /// The same error inside a stage.
    pub fn in_stage(mut self, stage: &str) -> Self {
        self.stage = Some(stage.to_string());
        self
    }

    /// The same error about a field.
    pub fn on_field(mut self, field: &str) -> Self {
        if !field.is_empty() {
            self.field = Some(field.to_string());
        }
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column.max(1))?;
        }
        write!(f, ": ")?;
        if let Some(stage) = &self.stage {
            write!(f, "stage '{stage}': ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "field '{field}': ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for InputError {}

/// The closest of `candidates` to `word` by edit distance, if it is close enough to be a
/// likely typo ("did you mean").
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = edit_distance(word, c);
        if best.is_none_or(|(b, _)| d < b) {
            best = Some((d, c));
        }
    }
    let limit = (word.chars().count() / 3).max(2);
    best.filter(|(d, _)| *d <= limit).map(|(_, c)| c)
}

/// ", did you mean 'x'?" or nothing.
pub fn suggestion<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    match closest(word, candidates) {
        Some(c) => format!("; did you mean '{c}'?"),
        None => String::new(),
    }
}

/// Levenshtein distance over characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_closest_key() {
        assert_eq!(
            closest("betta", ["beta", "cohesion", "alpha"]),
            Some("beta")
        );
        assert_eq!(closest("zzzzzz", ["beta", "cohesion"]), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn message_names_file_line_column_stage_and_field() {
        let e = InputError::at("pipelines/paper.yaml", (41, 7), "unknown field")
            .in_stage("rupture")
            .on_field("betta");
        assert_eq!(
            e.to_string(),
            "pipelines/paper.yaml:41:7: stage 'rupture': field 'betta': unknown field"
        );
    }
}
