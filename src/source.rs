//! Where each key of a scene file is: the spans of every key and value of the parsed TOML
//! document, so that an error found after parsing (a negative length, a start beyond the joint
//! limits) can name the file, line and column of the offending key.
//!
//! Paths are dotted with indices, as the crates name their fields: `arm.link_lengths_m[1]`,
//! `obstacles[2].size_m`, `plant.drive.command_limit`.

use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

use crate::Error;

/// One key (or array element) of the document.
#[derive(Clone, Debug)]
struct Entry {
    path: String,
    /// The key itself (for array elements: the element).
    key: Range<usize>,
    /// Its value.
    value: Range<usize>,
}

/// The spans of a scene document, and the file it came from.
#[derive(Clone, Debug)]
pub(crate) struct SourceMap {
    path: PathBuf,
    line_starts: Vec<usize>,
    entries: Vec<Entry>,
}

fn walk(prefix: &str, value: &DeValue<'_>, out: &mut Vec<Entry>) {
    match value {
        DeValue::Table(t) => {
            for (k, v) in t.iter() {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                out.push(Entry { path: path.clone(), key: k.span(), value: v.span() });
                walk(&path, v.get_ref(), out);
            }
        }
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let path = format!("{prefix}[{i}]");
                out.push(Entry { path: path.clone(), key: e.span(), value: e.span() });
                walk(&path, e.get_ref(), out);
            }
        }
        _ => {}
    }
}

/// Strips the last `.key` or `[i]` of a path; `None` at the top.
fn parent(path: &str) -> Option<&str> {
    let cut = path.rfind(['.', '['])?;
    Some(&path[..cut])
}

impl SourceMap {
    /// Parses `text` (the content of `path`) and records its spans.
    ///
    /// # Errors
    /// [`Error::Scene`] for a TOML syntax error, at its position.
    pub fn parse(path: &Path, text: &str) -> Result<SourceMap, Error> {
        let mut map = SourceMap {
            path: path.to_path_buf(),
            line_starts: std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)).collect(),
            entries: Vec::new(),
        };
        let doc = DeTable::parse(text).map_err(|e| map.toml_error(&e))?;
        walk("", &DeValue::Table(doc.into_inner()), &mut map.entries);
        Ok(map)
    }

    /// 1-based line and column of a byte offset.
    fn position(&self, offset: usize) -> (usize, usize) {
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        (line, offset - self.line_starts[line - 1] + 1)
    }

    fn entry(&self, path: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.path == path)
    }

    /// The error for a problem with `field` (a path as the crates name it). The position is that
    /// of the field's key, or of the nearest enclosing key present in the file (a defaulted field
    /// points at its table), or line 1.
    pub fn error_at(&self, field: &str, message: impl Into<String>) -> Error {
        let mut p = Some(field);
        let mut offset = 0;
        while let Some(q) = p {
            if let Some(e) = self.entry(q) {
                offset = e.key.start;
                break;
            }
            p = parent(q);
        }
        let (line, column) = self.position(offset);
        Error::Scene {
            path: self.path.clone(),
            line,
            column,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// The error for a TOML syntax or deserialisation error: at its span, naming the deepest key
    /// whose key or value holds that span (for `unknown field` errors, the unknown key itself).
    pub fn toml_error(&self, e: &toml::de::Error) -> Error {
        let msg = e.message().trim_end().replace('\n', "; ");
        let start = e.span().map_or(0, |s| s.start);
        let mut field = self
            .entries
            .iter()
            .filter(|en| en.key.contains(&start) || en.value.contains(&start) || en.key.start == start)
            .max_by_key(|en| en.path.len())
            .map(|en| en.path.clone())
            .unwrap_or_default();
        let mut offset = start;
        // `unknown field `x`` inside an internally tagged table points at the table: find the key.
        if let Some(name) = msg.strip_prefix("unknown field `").and_then(|r| r.split('`').next()) {
            let candidate = if field.is_empty() || field.ends_with(&format!(".{name}")) || field == name {
                field.clone()
            } else {
                format!("{field}.{name}")
            };
            if let Some(en) = self.entry(&candidate) {
                field = candidate;
                offset = en.key.start;
            }
        }
        let (line, column) = self.position(offset);
        let message = if field.is_empty() { msg } else { format!("{field}: {msg}") };
        Error::Scene { path: self.path.clone(), line, column, field, message }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"x\"\n[arm]\nlink_lengths_m = [0.4, 0.3]\n\n[[obstacles]]\nkind = \"circle\"\n\
                        center_m = [1.0, 2.0]\nradius_m = 0.1\n";

    fn at(e: Error) -> (usize, usize, String) {
        match e {
            Error::Scene { line, column, field, .. } => (line, column, field),
            other => panic!("{other}"),
        }
    }

    #[test]
    fn fields_are_found_at_their_keys() {
        let m = SourceMap::parse("s.toml".as_ref(), TEXT).unwrap();
        assert_eq!(at(m.error_at("arm.link_lengths_m[1]", "bad")), (3, 24, "arm.link_lengths_m[1]".into()));
        assert_eq!(at(m.error_at("obstacles[0].radius_m", "bad")).0, 8);
        // a defaulted field points at its table's header
        assert_eq!(at(m.error_at("arm.link_widths_m[0]", "bad")).0, 2);
        // nothing at all: line 1
        assert_eq!(at(m.error_at("plant.step_s", "bad")).0, 1);
    }

    #[test]
    fn syntax_errors_carry_their_position() {
        let e = SourceMap::parse("s.toml".as_ref(), "[arm]\nlink_lengths_m = [0.4,\n").unwrap_err();
        let Error::Scene { line, .. } = &e else { panic!() };
        assert!(*line >= 2, "{e}");
        assert!(!e.to_string().contains('\n'));
    }
}
