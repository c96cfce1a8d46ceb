//! Reading a TOML file so that every problem is found in one pass.
//!
//! serde with `deny_unknown_fields` stops at the first unknown key or wrong
//! type. Here the file is first parsed into a spanned tree
//! ([`toml::de::DeTable`]); each section is then checked against the fields
//! of its serde struct: an unknown key becomes a [`Diagnostic`] with its line
//! and the closest known key ("did you mean `focal_length_mm`?"), a value
//! that does not deserialise into its field becomes a wrong-type diagnostic,
//! and both are removed from the tree. What is left deserialises without
//! error, with the spans of the original text, so the range checks that
//! follow still name the right lines.

use crate::error::{Diagnostic, DiagnosticKind};
use serde::de::{self, DeserializeOwned, Visitor};
use std::ops::Range;
use toml::de::{DeTable, DeValue, Deserializer};
use toml::Spanned;

/// 1-based line of byte offset `at` in `text`.
pub(crate) fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// The dotted key written on 1-based `line` (`section.key`), if the line
/// holds one; the section alone on a header line.
fn key_at_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?.trim();
    let section = lines[..line - 1]
        .iter()
        .rev()
        .map(|l| l.trim())
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let key = here.split('=').next()?.trim();
    if key.is_empty() || key.starts_with('[') || !here.contains('=') {
        return section;
    }
    Some(match section {
        Some(s) => format!("{s}.{key}"),
        None => key.to_string(),
    })
}

/// Optimal-string-alignment edit distance: insertions, deletions,
/// substitutions and transpositions of neighbours each cost 1 (Damerau's
/// restricted form), over `char`s.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    // rows i-2, i-1, i of the dynamic-programming table
    let mut two_back: Vec<usize> = vec![0; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut row = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            row[j] = (prev[j] + 1).min(row[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                row[j] = row[j].min(two_back[j - 2] + 1);
            }
        }
        two_back = std::mem::replace(&mut prev, row);
    }
    prev[b.len()]
}

/// The known key closest to `word`: edit distance ≤ 2, or one of the two a
/// prefix of the other (at least 3 characters shared); the smallest distance
/// wins, ties go to the first listed.
pub(crate) fn suggest<'k>(word: &str, known: &[&'k str]) -> Option<&'k str> {
    let prefix = |k: &str| {
        let short = word.len().min(k.len());
        short >= 3 && (k.starts_with(word) || word.starts_with(k))
    };
    known
        .iter()
        .map(|k| (edit_distance(word, k), *k))
        .filter(|(d, k)| *d <= 2 || prefix(k))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// The field names of a serde-derived struct, as its `Deserialize`
/// implementation announces them (renames applied).
pub(crate) fn struct_fields<T: DeserializeOwned>() -> &'static [&'static str] {
    match T::deserialize(FieldProbe) {
        Err(Probe::Fields(f)) => f,
        _ => &[],
    }
}

/// A deserializer that only records the fields a struct asks for.
struct FieldProbe;

#[derive(Debug)]
enum Probe {
    Fields(&'static [&'static str]),
    NotAStruct,
}

impl std::fmt::Display for Probe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("field probe")
    }
}

impl std::error::Error for Probe {}

impl de::Error for Probe {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Probe::NotAStruct
    }
}

impl<'de> de::Deserializer<'de> for FieldProbe {
    type Error = Probe;
    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Probe> {
        Err(Probe::NotAStruct)
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Probe> {
        Err(Probe::Fields(fields))
    }
    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map enum identifier ignored_any
    }
}

/// The spanned tree of a file and the problems found so far.
pub(crate) struct Reader<'t> {
    text: &'t str,
    /// Problems found (unknown keys, wrong types).
    pub problems: Vec<Diagnostic>,
}

impl<'t> Reader<'t> {
    /// Parses `text`; a syntax error is the one problem returned.
    pub fn parse(
        text: &'t str,
        hint: &str,
    ) -> Result<(Self, Spanned<DeTable<'t>>), Vec<Diagnostic>> {
        match DeTable::parse(text) {
            Ok(root) => Ok((
                Reader {
                    text,
                    problems: Vec::new(),
                },
                root,
            )),
            Err(e) => {
                let line = e.span().map(|s| line_of(text, s.start));
                let key = line
                    .and_then(|l| key_at_line(text, l))
                    .unwrap_or_else(|| "(file)".into());
                Err(vec![Diagnostic::new(
                    key,
                    line,
                    DiagnosticKind::Syntax,
                    e.message().trim().to_string() + hint,
                )])
            }
        }
    }

    fn line(&self, span: Range<usize>) -> usize {
        line_of(self.text, span.start)
    }

    /// Checks the entries of `table`, the section named `section` (`""` at
    /// the top level), against the fields of `T`: unknown keys and values
    /// that do not deserialise are reported and removed. Check nested
    /// sections first: a parent's check deserialises its children.
    pub fn section<T: DeserializeOwned>(&mut self, section: &str, table: &mut DeTable<'_>) {
        let known = struct_fields::<T>();
        let dotted = |name: &str| {
            if section.is_empty() {
                name.to_string()
            } else {
                format!("{section}.{name}")
            }
        };
        let entries = std::mem::replace(table, DeTable::new());
        for (k, v) in entries {
            let name: &str = k.get_ref();
            if !known.contains(&name) {
                let line = self.line(k.span());
                self.problems
                    .push(Diagnostic::unknown_key(section, name, line, known));
                continue;
            }
            let mut one = DeTable::new();
            one.insert(k.clone(), v.clone());
            match T::deserialize(Deserializer::from(Spanned::new(v.span(), one))) {
                Ok(_) => {
                    table.insert(k, v);
                }
                Err(e) => {
                    let reason = e.message().trim().to_string();
                    self.problems.push(Diagnostic::new(
                        dotted(name),
                        Some(self.line(v.span())),
                        DiagnosticKind::WrongType {
                            reason: reason.clone(),
                        },
                        reason,
                    ));
                }
            }
        }
    }

    /// Deserialises the checked tree into `T`.
    pub fn finish<T: DeserializeOwned>(
        &mut self,
        root: Spanned<DeTable<'_>>,
        hint: &str,
    ) -> Option<T> {
        match T::deserialize(Deserializer::from(root)) {
            Ok(t) => Some(t),
            Err(e) => {
                let line = e.span().map(|s| self.line(s));
                self.problems.push(Diagnostic::new(
                    "(file)",
                    line,
                    DiagnosticKind::Syntax,
                    e.message().trim().to_string() + hint,
                ));
                None
            }
        }
    }
}

/// The sub-table `key` of `table`, when it is one.
pub(crate) fn table_mut<'a, 'i>(
    table: &'a mut DeTable<'i>,
    key: &str,
) -> Option<&'a mut DeTable<'i>> {
    match table.get_mut(key)?.get_mut() {
        DeValue::Table(t) => Some(t),
        _ => None,
    }
}

/// The tables of the array `key` of `table` (an array of tables), with
/// their index.
pub(crate) fn tables_of<'a, 'i>(
    table: &'a mut DeTable<'i>,
    key: &str,
) -> Vec<(usize, &'a mut DeTable<'i>)> {
    match table.get_mut(key).map(|v| v.get_mut()) {
        Some(DeValue::Array(a)) => a
            .iter_mut()
            .enumerate()
            .filter_map(|(k, v)| match v.get_mut() {
                DeValue::Table(t) => Some((k, t)),
                _ => None,
            })
            .collect(),
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_edits_and_transpositions() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("abc", ""), 3);
        assert_eq!(edit_distance("", "ab"), 2);
        assert_eq!(edit_distance("f_number", "f_number"), 0);
        assert_eq!(edit_distance("f_numbr", "f_number"), 1);
        assert_eq!(edit_distance("focal_lenght_mm", "focal_length_mm"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("ab", "ba"), 1);
        assert_eq!(edit_distance("µm", "um"), 1);
    }

    #[test]
    fn suggestions_take_the_closest_key_or_a_prefix() {
        let known = [
            "wavelength_nm",
            "wavelengths_nm",
            "focal_length_mm",
            "f_number",
        ];
        assert_eq!(suggest("focal_lenght_mm", &known), Some("focal_length_mm"));
        assert_eq!(suggest("focal_length", &known), Some("focal_length_mm"));
        assert_eq!(suggest("wavelength", &known), Some("wavelength_nm"));
        assert_eq!(suggest("fnumber", &known), Some("f_number"));
        assert_eq!(suggest("bogus_key", &known), None);
        assert_eq!(suggest("f", &known), None);
    }

    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Two {
        alpha: Option<f64>,
        #[serde(rename = "beta_waves")]
        beta: Option<i64>,
    }

    #[test]
    fn the_probe_lists_a_structs_fields() {
        assert_eq!(struct_fields::<Two>(), &["alpha", "beta_waves"]);
        assert!(struct_fields::<f64>().is_empty());
    }

    #[test]
    fn a_section_check_reports_and_removes_every_bad_key() {
        let text = "alpah = 1\nbeta_waves = \"x\"\nalpha = 2\n";
        let (mut r, mut root) = Reader::parse(text, "").unwrap();
        r.section::<Two>("s", root.get_mut());
        assert_eq!(r.problems.len(), 2, "{:?}", r.problems);
        assert_eq!(r.problems[0].key, "s.alpah");
        assert_eq!(r.problems[0].line, Some(1));
        assert_eq!(r.problems[0].suggestion(), Some("alpha"));
        assert_eq!(r.problems[1].key, "s.beta_waves");
        assert_eq!(r.problems[1].line, Some(2));
        assert!(matches!(
            r.problems[1].kind,
            DiagnosticKind::WrongType { .. }
        ));
        let two: Two = r.finish(root, "").unwrap();
        assert_eq!(two.alpha, Some(2.0));
        assert!(r.problems.len() == 2);
    }
}
