//! Editing a design's TOML table by dotted key, the one rule shared by the
//! Python `Design.with_` and the sweep's axes: a key is `section.key`
//! (any depth), or a bare key name set in exactly one section. A segment
//! `name[K]` is element `K` (from 0) of the list `name`: a table of an array
//! of tables on the way (`pupil.phase[0].alpha_waves`, the first phase
//! term's), or one value of a list at the end
//! (`analysis.mtf_frequencies_cyc_per_mm[1]`).

use std::fmt;

/// Why a key could not be set, with the fix.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyError {
    /// The key as given.
    pub key: String,
    /// What is wrong with it.
    pub problem: String,
    /// What to write instead.
    pub fix: String,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}; {}", self.key, self.problem, self.fix)
    }
}

impl std::error::Error for KeyError {}

fn key_error(key: &str, problem: impl Into<String>, fix: impl Into<String>) -> KeyError {
    KeyError {
        key: key.to_string(),
        problem: problem.into(),
        fix: fix.into(),
    }
}

/// The path of `key` in `table`: its dotted segments, or for a bare name
/// the one section that sets it. A bare name that is a top-level key, or
/// whose value is a table (a section given whole), stays top-level.
///
/// # Errors
/// A bare name that no section or several sections set.
pub fn key_path(
    table: &toml::Table,
    key: &str,
    value_is_table: bool,
) -> Result<Vec<String>, KeyError> {
    if key.contains('.') {
        if key.split('.').any(str::is_empty) {
            return Err(key_error(
                key,
                "an empty segment",
                "write section.key, e.g. optics.f_number",
            ));
        }
        return Ok(key.split('.').map(str::to_string).collect());
    }
    if key.is_empty() {
        return Err(key_error(
            "key",
            "''",
            "give a key name, e.g. optics.f_number",
        ));
    }
    if table.contains_key(key) || value_is_table {
        return Ok(vec![key.to_string()]);
    }
    let owners: Vec<&String> = table
        .iter()
        .filter(|(_, v)| v.as_table().is_some_and(|t| t.contains_key(key)))
        .map(|(s, _)| s)
        .collect();
    match owners.as_slice() {
        [one] => Ok(vec![(*one).clone(), key.to_string()]),
        [] => Err(key_error(
            key,
            "a key the design does not set",
            "name it with its section, e.g. optics.f_number or sampling.pupil_samples",
        )),
        many => Err(key_error(
            key,
            format!(
                "a key of several sections ({})",
                many.iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "name it with its section, e.g. optics.f_number",
        )),
    }
}

/// Sets `key` to `value` in `table` (`None` removes it). Missing sections
/// on the way are created; a table value given for an existing section is
/// merged into it key by key.
///
/// # Errors
/// As [`key_path`], and a segment that names a value that is not a section.
pub fn set_key(
    table: &mut toml::Table,
    key: &str,
    value: Option<toml::Value>,
) -> Result<(), KeyError> {
    let path = key_path(table, key, matches!(value, Some(toml::Value::Table(_))))?;
    let Some((last, parents)) = path.split_last() else {
        return Err(key_error("key", "''", "give a key name"));
    };
    let mut t = table;
    for p in parents {
        let entry = match indexed(key, p)? {
            Some((name, k)) => element(key, t, name, k)?,
            None => t
                .entry(p.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
        };
        t = entry.as_table_mut().ok_or_else(|| {
            key_error(
                key,
                format!("{p} is not a section"),
                "give section.key with an existing section",
            )
        })?;
    }
    if let Some((name, k)) = indexed(key, last)? {
        let Some(v) = value else {
            return Err(key_error(
                key,
                "removing one element of a list",
                format!("set the whole list {name} instead"),
            ));
        };
        *element(key, t, name, k)? = v;
        return Ok(());
    }
    match value {
        Some(toml::Value::Table(new)) if t.get(last).is_some_and(toml::Value::is_table) => {
            if let Some(toml::Value::Table(old)) = t.get_mut(last) {
                old.extend(new);
            }
        }
        Some(v) => {
            t.insert(last.clone(), v);
        }
        None => {
            t.remove(last);
        }
    }
    Ok(())
}

/// `name[K]` as `(name, K)`; `None` for a plain segment.
fn indexed<'a>(key: &str, segment: &'a str) -> Result<Option<(&'a str, usize)>, KeyError> {
    let Some(open) = segment.find('[') else {
        return Ok(None);
    };
    let (name, rest) = segment.split_at(open);
    let k = rest
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .and_then(|r| r.parse::<usize>().ok());
    match k {
        Some(k) if !name.is_empty() => Ok(Some((name, k))),
        _ => Err(key_error(
            key,
            format!("{segment} is not name[K]"),
            "index a list from 0, e.g. pupil.phase[0].alpha_waves",
        )),
    }
}

/// Element `k` of the existing list `name` of `t`.
fn element<'t>(
    key: &str,
    t: &'t mut toml::Table,
    name: &str,
    k: usize,
) -> Result<&'t mut toml::Value, KeyError> {
    let Some(list) = t.get_mut(name).and_then(toml::Value::as_array_mut) else {
        return Err(key_error(
            key,
            format!("{name} is not a list the design sets"),
            "index only a list the base design has, e.g. pupil.phase[0] for its first [[pupil.phase]]",
        ));
    };
    let n = list.len();
    list.get_mut(k).ok_or_else(|| {
        key_error(
            key,
            format!("{name} has {n} element(s), so [{k}] is beyond it"),
            format!("index from 0 to {}", n.saturating_sub(1)),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(s: &str) -> toml::Table {
        s.parse().unwrap()
    }

    #[test]
    fn dotted_and_bare_keys_land_in_their_section() {
        let mut t = table("[optics]\nf_number = 2.0\n[sampling]\npupil_samples = 256\n");
        set_key(&mut t, "optics.f_number", Some(toml::Value::Float(4.0))).unwrap();
        set_key(&mut t, "pupil_samples", Some(toml::Value::Integer(512))).unwrap();
        set_key(
            &mut t,
            "detector.pixel_pitch_um",
            Some(toml::Value::Float(2.0)),
        )
        .unwrap();
        assert_eq!(t["optics"]["f_number"].as_float(), Some(4.0));
        assert_eq!(t["sampling"]["pupil_samples"].as_integer(), Some(512));
        assert_eq!(t["detector"]["pixel_pitch_um"].as_float(), Some(2.0));
    }

    #[test]
    fn ambiguous_unknown_and_non_section_keys_are_refused() {
        let mut t = table("name = \"x\"\n[a]\nk = 1\n[b]\nk = 2\n");
        let e = set_key(&mut t, "k", Some(toml::Value::Integer(3))).unwrap_err();
        assert!(e.problem.contains("several sections (a, b)"), "{e}");
        let e = set_key(&mut t, "nope", Some(toml::Value::Integer(3))).unwrap_err();
        assert!(e.problem.contains("does not set"), "{e}");
        let e = set_key(&mut t, "name.x", Some(toml::Value::Integer(3))).unwrap_err();
        assert!(e.problem.contains("name is not a section"), "{e}");
        let e = set_key(&mut t, "a..k", Some(toml::Value::Integer(3))).unwrap_err();
        assert!(e.problem.contains("empty segment"), "{e}");
    }

    #[test]
    fn an_index_reaches_one_table_of_an_array_or_one_value_of_a_list() {
        let mut t = table(
            "[pupil]\nshape = \"square\"\n[[pupil.phase]]\nkind = \"defocus\"\nw20_waves = 0.5\n\
             [[pupil.phase]]\nkind = \"cubic\"\nalpha_waves = 5.0\n[analysis]\nf = [1.0, 2.0]\n",
        );
        set_key(
            &mut t,
            "pupil.phase[1].alpha_waves",
            Some(toml::Value::Float(9.0)),
        )
        .unwrap();
        set_key(&mut t, "analysis.f[0]", Some(toml::Value::Float(3.0))).unwrap();
        assert_eq!(t["pupil"]["phase"][1]["alpha_waves"].as_float(), Some(9.0));
        assert_eq!(t["pupil"]["phase"][0]["w20_waves"].as_float(), Some(0.5));
        assert_eq!(t["analysis"]["f"][0].as_float(), Some(3.0));
        assert_eq!(t["analysis"]["f"][1].as_float(), Some(2.0));
        let e = set_key(
            &mut t,
            "pupil.phase[2].alpha_waves",
            Some(toml::Value::Float(1.0)),
        )
        .unwrap_err();
        assert!(
            e.problem.contains("has 2 element(s)") && e.fix.contains("0 to 1"),
            "{e}"
        );
        let e = set_key(&mut t, "pupil.shape[0]", Some(toml::Value::Float(1.0))).unwrap_err();
        assert!(e.problem.contains("not a list"), "{e}");
        let e = set_key(
            &mut t,
            "pupil.phase[x].alpha_waves",
            Some(toml::Value::Float(1.0)),
        )
        .unwrap_err();
        assert!(e.problem.contains("not name[K]"), "{e}");
        assert!(set_key(&mut t, "analysis.f[1]", None).is_err());
    }

    #[test]
    fn a_section_table_merges_and_none_removes() {
        let mut t = table("[sampling]\npupil_samples = 256\npsf_samples = 512\n");
        let mut new = toml::Table::new();
        new.insert("pupil_samples".into(), toml::Value::Integer(128));
        set_key(&mut t, "sampling", Some(toml::Value::Table(new))).unwrap();
        assert_eq!(t["sampling"]["pupil_samples"].as_integer(), Some(128));
        assert_eq!(t["sampling"]["psf_samples"].as_integer(), Some(512));
        set_key(&mut t, "sampling.psf_samples", None).unwrap();
        assert!(!t["sampling"]
            .as_table()
            .unwrap()
            .contains_key("psf_samples"));
    }
}
