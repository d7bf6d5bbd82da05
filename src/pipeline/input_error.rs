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

#[cfg(test)]
mod tests {
    use super::*;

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
