//! Problems found in a scenario file, each located by file, line and column.

use std::fmt;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

/// Most problems reported for one file (a file of a million bad keys would print a million
/// lines); one more says that there are others.
pub const MAX_DIAGNOSTICS: usize = 200;

/// One problem in a scenario file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file as the user named it (or `<input>` for a string).
    pub file: String,
    /// 1-based line of the offending text.
    pub line: usize,
    /// 1-based column (in characters) of the offending text.
    pub column: usize,
    /// What is wrong, for a person.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )
    }
}

/// Every problem found in a scenario file, in file order. `Display` prints one
/// `FILE:LINE:COL: message` per line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioErrors {
    /// The problems, sorted by line and column.
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for ScenarioErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioErrors {}

/// One step of a path into the TOML tree: a key of a table or an index into an array.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Seg<'a> {
    /// A table key.
    Key(&'a str),
    /// An array index.
    Index(usize),
}

/// Turns byte offsets into lines and columns, and collects diagnostics.
pub(crate) struct Reporter<'a> {
    file: String,
    text: &'a str,
    line_starts: Vec<usize>,
    pub(crate) diagnostics: Vec<Diagnostic>,
}

impl<'a> Reporter<'a> {
    pub(crate) fn new(file: &str, text: &'a str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Self {
            file: file.to_string(),
            text,
            line_starts,
            diagnostics: Vec::new(),
        }
    }

    /// 1-based line and column of byte `offset`.
    pub(crate) fn locate(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset) - 1;
        let start = self.line_starts[line];
        let column = self
            .text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count());
        (line + 1, column + 1)
    }

    /// Records `message` at byte `offset`.
    pub(crate) fn at(&mut self, offset: usize, message: impl Into<String>) {
        let (line, column) = self.locate(offset);
        self.diagnostics.push(Diagnostic {
            file: self.file.clone(),
            line,
            column,
            message: message.into(),
        });
    }

    /// Records a TOML parse or deserialisation error at its own span.
    pub(crate) fn toml_error(&mut self, e: &toml::de::Error, fallback: usize) {
        let offset = e.span().map_or(fallback, |s| s.start);
        let message = e.message().trim().replace('\n', " ");
        self.at(offset, message);
    }

    /// Whether enough problems are known that looking for more is not worth it (the checks
    /// of a million bad keys would take seconds for messages nobody reads).
    pub(crate) fn full(&self) -> bool {
        self.diagnostics.len() > MAX_DIAGNOSTICS
    }

    /// Sorted diagnostics (the first [`MAX_DIAGNOSTICS`], then one that says there are more),
    /// or `Ok` when there are none.
    pub(crate) fn finish(mut self) -> Result<(), ScenarioErrors> {
        if self.diagnostics.is_empty() {
            return Ok(());
        }
        self.diagnostics.sort_by_key(|d| (d.line, d.column));
        self.diagnostics.dedup();
        if self.diagnostics.len() > MAX_DIAGNOSTICS {
            self.diagnostics.truncate(MAX_DIAGNOSTICS + 1);
            let last = &mut self.diagnostics[MAX_DIAGNOSTICS];
            last.message = "further problems from here on not shown".to_string();
        }
        Err(ScenarioErrors {
            diagnostics: self.diagnostics,
        })
    }
}

/// Byte span of the deepest element of `path` present in the tree: the key itself when the path
/// ends on a key, the value for an index; the document start when nothing matches.
pub(crate) fn span_at(root: &DeTable<'_>, path: &[Seg<'_>]) -> Range<usize> {
    let mut best = 0..0;
    let mut table: Option<&DeTable<'_>> = Some(root);
    let mut array: Option<&DeArray<'_>> = None;
    for (i, seg) in path.iter().enumerate() {
        let value: &Spanned<DeValue<'_>> = match *seg {
            Seg::Key(k) => {
                let Some((key, value)) = table.and_then(|t| t.get_key_value(k)) else {
                    break;
                };
                best = if i + 1 == path.len() {
                    key.span()
                } else {
                    value.span()
                };
                value
            }
            Seg::Index(n) => {
                let Some(value) = array.and_then(|a| a.get(n)) else {
                    break;
                };
                best = value.span();
                value
            }
        };
        table = value.get_ref().as_table();
        array = value.get_ref().as_array();
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_counts_lines_and_characters_from_one() {
        let r = Reporter::new("f", "ab\nçd = 1\n");
        assert_eq!(r.locate(0), (1, 1));
        assert_eq!(r.locate(3), (2, 1));
        // 'ç' is two bytes but one column.
        assert_eq!(r.locate(5), (2, 2));
    }

    #[test]
    fn a_flood_of_problems_is_cut_to_the_first_ones_and_a_count() {
        let text = "x\n".repeat(1000);
        let mut r = Reporter::new("f", &text);
        for i in 0..1000 {
            r.at(2 * i, "bad");
        }
        let e = r.finish().unwrap_err();
        assert_eq!(e.diagnostics.len(), MAX_DIAGNOSTICS + 1);
        assert_eq!(e.diagnostics[MAX_DIAGNOSTICS].line, MAX_DIAGNOSTICS + 1);
        assert_eq!(
            e.diagnostics[MAX_DIAGNOSTICS].message,
            "further problems from here on not shown"
        );
    }

    #[test]
    fn span_at_finds_nested_keys_and_array_elements() {
        let text = "[a]\nb = 1\n[[t]]\nx = 2\n[[t]]\ny = [1, 2]\n";
        let root = DeTable::parse(text).unwrap();
        let r = Reporter::new("f", text);
        let s = span_at(root.get_ref(), &[Seg::Key("a"), Seg::Key("b")]);
        assert_eq!(r.locate(s.start), (2, 1));
        let s = span_at(
            root.get_ref(),
            &[Seg::Key("t"), Seg::Index(1), Seg::Key("y")],
        );
        assert_eq!(r.locate(s.start), (6, 1));
        // A missing key falls back to its parent.
        let s = span_at(root.get_ref(), &[Seg::Key("a"), Seg::Key("zz")]);
        assert_eq!(r.locate(s.start).0, 1);
    }
}
