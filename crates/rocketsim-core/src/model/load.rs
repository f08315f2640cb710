//! Reading a vehicle file: TOML text → (overrides) → [`VehicleFile`], with file:line errors.

use serde::Deserialize;

use super::schema::VehicleFile;
use super::source::Source;
use super::spans::SpanIndex;
use crate::error::{InputError, InputErrors};

/// A change to one declared value, by dotted key (`engines.core_1.thrust_scale`).
///
/// Array elements are addressed by index (`sequence[3].at_s`) or, for arrays of tables with a
/// `name`, by that name (`sequence.stage2_cutoff.at_s`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Override {
    /// Dotted key.
    pub key: String,
    /// New value.
    pub value: toml::Value,
}

impl Override {
    /// An override of `key` with `value`.
    pub fn new(key: impl Into<String>, value: impl Into<toml::Value>) -> Self {
        Self {
            key: key.into(),
            value: value.into(),
        }
    }

    /// One `KEY=VALUE` assignment, as the command line's `--set` and an FMU's `overrides`
    /// parameter write it. The value is TOML (`12.5`, `true`, `[1.0, 2.0]`, `"text"`); a bare
    /// word that is not TOML (`wgs84`) is taken as a string.
    pub fn parse(assignment: &str) -> Result<Override, String> {
        let Some((key, value)) = assignment.split_once('=') else {
            return Err(format!(
                "`{}` is not an assignment: write KEY=VALUE, e.g. `engines.core_1.thrust_scale=1.02`",
                assignment.trim()
            ));
        };
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(format!("`{}` names no key before `=`", assignment.trim()));
        }
        if value.is_empty() {
            return Err(format!("`{key}=` gives no value"));
        }
        let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"));
        let bare_word = value
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.+".contains(c))
            && value.starts_with(|c: char| c.is_ascii_alphabetic());
        match parsed {
            Some(v) => Ok(Override::new(key, v)),
            None if bare_word => Ok(Override::new(key, value)),
            None => Err(format!(
                "`{key}={value}`: the value is not a number, true/false, a \"string\" or an [array]"
            )),
        }
    }

    /// Assignments separated by `;` (`a.b=1; c.d="x"`), as an FMU's `overrides` parameter
    /// holds them; a `;` inside quotes belongs to its string. Blank entries are skipped.
    pub fn parse_list(text: &str) -> Result<Vec<Override>, String> {
        let mut parts = Vec::new();
        let (mut start, mut quote) = (0, None);
        for (i, c) in text.char_indices() {
            match (quote, c) {
                (None, '"' | '\'') => quote = Some(c),
                (Some(q), _) if c == q => quote = None,
                (None, ';') => {
                    parts.push(&text[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&text[start..]);
        parts
            .into_iter()
            .filter(|p| !p.trim().is_empty())
            .map(Override::parse)
            .collect()
    }
}

/// A parsed vehicle file with what is needed to point at its lines.
#[derive(Debug, Clone)]
pub struct ParsedFile {
    /// The declaration.
    pub file: VehicleFile,
    /// Lines of its keys.
    pub spans: SpanIndex,
    /// The file's name in messages.
    pub name: String,
}

impl ParsedFile {
    /// An error at a dotted key of this file.
    pub fn error_at(&self, key: &str, message: impl Into<String>) -> InputError {
        let mut e = InputError::new(&self.name, message).with_key(key);
        e.line = self.spans.line_of(key);
        e
    }
}

/// Reads and deserializes the vehicle file of `source`, applying `overrides` first.
pub fn parse(source: &Source, overrides: &[Override]) -> Result<ParsedFile, InputErrors> {
    let name = source.vehicle_name();
    let text = source.read_vehicle()?;
    parse_text(&name, &text, overrides)
}

/// What was read and parsed for a vehicle, its declaration's TOML and its tables, shared by
/// every vehicle made from it with other overrides ([`super::Vehicle::with_overrides`]: a
/// campaign's runs), so that none of them reads or parses a file again. Reading the file and
/// its tables anew for each run was a third of a point-mass campaign run's time; it also
/// means every run of a campaign flies the files as they were when the vehicle was loaded.
#[derive(Debug, Default)]
pub struct ReadOnce {
    /// The vehicle file's text, as first read.
    text: std::sync::OnceLock<String>,
    /// Its TOML table (before any override), parsed when overrides first ask for it.
    table: std::sync::OnceLock<toml::Table>,
    /// Each table parsed, by its path relative to the vehicle file and its text columns.
    tables: std::sync::Mutex<TablesRead>,
}

/// A parsed table and its text columns, by (path, text columns).
type TablesRead =
    std::collections::HashMap<(String, Vec<String>), (crate::table::CsvTable, Vec<Vec<String>>)>;

impl ReadOnce {
    /// The table at `rel` of `source` with its text columns `text_columns`, parsed by `parse`
    /// the first time it is asked for (a table that fails is not kept: it fails again).
    pub(crate) fn table(
        &self,
        rel: &str,
        text_columns: &[&str],
        parse: impl FnOnce() -> Result<(crate::table::CsvTable, Vec<Vec<String>>), InputError>,
    ) -> Result<(crate::table::CsvTable, Vec<Vec<String>>), InputError> {
        let key = (
            rel.to_string(),
            text_columns.iter().map(|c| c.to_string()).collect(),
        );
        if let Some(t) = self.tables.lock().ok().and_then(|m| m.get(&key).cloned()) {
            return Ok(t);
        }
        let t = parse()?;
        if let Ok(mut m) = self.tables.lock() {
            m.insert(key, t.clone());
        }
        Ok(t)
    }
}

/// As [`parse`], the vehicle file read and its TOML parsed only the first time `read` is
/// asked for them.
pub(crate) fn parse_read_once(
    source: &Source,
    overrides: &[Override],
    read: &ReadOnce,
) -> Result<ParsedFile, InputErrors> {
    let name = source.vehicle_name();
    let text = match read.text.get() {
        Some(t) => t,
        None => {
            let t = source.read_vehicle()?;
            read.text.get_or_init(|| t)
        }
    };
    if overrides.is_empty() {
        // The common load: the declaration straight into its types, no TOML table.
        return parse_text(&name, text, overrides);
    }
    let spans = SpanIndex::new(text);
    let table = match read.table.get() {
        Some(t) => t,
        None => {
            let t =
                toml::from_str::<toml::Table>(text).map_err(|e| toml_error(&name, &spans, e))?;
            read.table.get_or_init(|| t)
        }
    };
    let file = overridden(table.clone(), overrides)?;
    Ok(ParsedFile { file, spans, name })
}

fn toml_error(name: &str, spans: &SpanIndex, e: toml::de::Error) -> InputError {
    let mut err = InputError::new(name, e.message().to_string());
    if let Some(span) = e.span() {
        err.line = Some(spans.line_of_offset(span.start));
        err.key = spans.key_at(span.start).map(str::to_string);
    }
    err
}

/// The declaration of `table` with `overrides` applied.
fn overridden(mut table: toml::Table, overrides: &[Override]) -> Result<VehicleFile, InputError> {
    for o in overrides {
        apply_override(&mut table, o)
            .map_err(|m| InputError::new("<overrides>", m).with_key(o.key.clone()))?;
    }
    VehicleFile::deserialize(toml::Value::Table(table)).map_err(|e| {
        let keys: Vec<&str> = overrides.iter().map(|o| o.key.as_str()).collect();
        InputError::new(
            "<overrides>",
            format!(
                "{} (after applying the overrides {})",
                e.message(),
                keys.join(", ")
            ),
        )
    })
}

/// Deserializes a vehicle file's text (named `name` in messages).
pub fn parse_text(
    name: &str,
    text: &str,
    overrides: &[Override],
) -> Result<ParsedFile, InputErrors> {
    let spans = SpanIndex::new(text);
    let to_error = |e: toml::de::Error| toml_error(name, &spans, e);
    let file = if overrides.is_empty() {
        toml::from_str::<VehicleFile>(text).map_err(to_error)?
    } else {
        overridden(toml::from_str(text).map_err(to_error)?, overrides)?
    };
    Ok(ParsedFile {
        file,
        spans,
        name: name.to_string(),
    })
}

enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn split_key(key: &str) -> Result<Vec<Step<'_>>, String> {
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (head, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if head.is_empty() && steps.is_empty() {
            return Err(format!(
                "`{key}` is not a dotted key (expected e.g. `engines.core_1.thrust_scale`)"
            ));
        }
        if !head.is_empty() {
            steps.push(Step::Key(head));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let end = stripped
                .find(']')
                .ok_or_else(|| format!("unclosed `[` in `{key}`"))?;
            let idx = stripped[..end]
                .parse()
                .map_err(|_| format!("`{}` is not an array index in `{key}`", &stripped[..end]))?;
            steps.push(Step::Index(idx));
            rest = &stripped[end + 1..];
        }
        if !rest.is_empty() {
            return Err(format!("unexpected `{rest}` in `{key}`"));
        }
    }
    Ok(steps)
}

fn apply_override(root: &mut toml::Table, o: &Override) -> Result<(), String> {
    let steps = split_key(&o.key)?;
    // In place: `set_path` writes only once it has found the whole path, so a failed
    // override leaves nothing half-applied (a copy of the declaration per override was a
    // third of a campaign run's time at point mass).
    let mut value = toml::Value::Table(std::mem::take(root));
    let set = set_path(&mut value, &steps, o);
    if let toml::Value::Table(t) = value {
        *root = t;
    }
    set
}

/// The value at a dotted key (the syntax of [`Override`]) of a declaration; an unknown
/// key's error lists the names valid where it went wrong.
pub fn get_path<'a>(root: &'a toml::Value, key: &str) -> Result<&'a toml::Value, String> {
    let mut cur = root;
    for step in split_key(key)? {
        cur = match (step, cur) {
            (Step::Key(k), toml::Value::Table(t)) => t.get(k).ok_or_else(|| {
                let names: Vec<&str> = t.keys().map(String::as_str).collect();
                format!("no `{k}` here (in `{key}`); valid: {}", names.join(", "))
            })?,
            (Step::Key(k), toml::Value::Array(a)) => a
                .iter()
                .find(|v| v.get("name").and_then(|n| n.as_str()) == Some(k))
                .ok_or_else(|| {
                    let names: Vec<&str> = a
                        .iter()
                        .filter_map(|v| v.get("name").and_then(|n| n.as_str()))
                        .collect();
                    format!(
                        "no element named `{k}` (in `{key}`); valid: {}",
                        names.join(", ")
                    )
                })?,
            (Step::Index(i), toml::Value::Array(a)) => a.get(i).ok_or_else(|| {
                format!(
                    "index {i} is past the end of an array of {} (in `{key}`)",
                    a.len()
                )
            })?,
            (_, other) => {
                return Err(format!(
                    "`{key}` goes inside a {}, which has no such key",
                    other.type_str()
                ));
            }
        };
    }
    Ok(cur)
}

fn set_path(cur: &mut toml::Value, steps: &[Step<'_>], o: &Override) -> Result<(), String> {
    let Some((step, rest)) = steps.split_first() else {
        *cur = o.value.clone();
        return Ok(());
    };
    let kind = cur.type_str();
    let next = match (step, cur) {
        (Step::Key(k), toml::Value::Table(t)) => {
            if rest.is_empty() {
                t.insert(k.to_string(), o.value.clone());
                return Ok(());
            }
            t.get_mut(*k)
                .ok_or_else(|| format!("no `{k}` is declared here (in `{}`)", o.key))?
        }
        (Step::Key(k), toml::Value::Array(a)) => a
            .iter_mut()
            .find(|v| v.get("name").and_then(|n| n.as_str()) == Some(*k))
            .ok_or_else(|| format!("no element named `{k}` in the array (in `{}`)", o.key))?,
        (Step::Index(idx), toml::Value::Array(a)) => {
            let len = a.len();
            a.get_mut(*idx).ok_or_else(|| {
                format!(
                    "index {idx} is past the end of an array of {len} (in `{}`)",
                    o.key
                )
            })?
        }
        _ => {
            return Err(format!(
                "`{}` goes inside a {kind}, which has no such key",
                o.key
            ));
        }
    };
    set_path(next, rest, o)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = r#"
[vehicle]
name = "mini"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0

[segments.body]
dry_mass_kg = 10.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 1.0, yy = 1.0, zz = 1.0 }
"#;

    #[test]
    fn assignments_parse_as_toml_values_and_bare_words_as_strings() {
        let o = Override::parse(" segments.body.dry_mass_kg = 12.5 ").unwrap();
        assert_eq!(o, Override::new("segments.body.dry_mass_kg", 12.5));
        assert_eq!(
            Override::parse("a.b=3").unwrap().value,
            toml::Value::Integer(3)
        );
        assert_eq!(
            Override::parse("a=true").unwrap().value,
            toml::Value::Boolean(true)
        );
        assert_eq!(
            Override::parse("environment.earth=wgs84").unwrap().value,
            toml::Value::String("wgs84".into())
        );
        assert_eq!(
            Override::parse("a=[1.0, 2.0]").unwrap().value,
            toml::Value::Array(vec![1.0.into(), 2.0.into()])
        );
        let list = Override::parse_list(r#"a=1; b="x;y" ;; c=2.5"#).unwrap();
        let keys: Vec<&str> = list.iter().map(|o| o.key.as_str()).collect();
        assert_eq!(keys, ["a", "b", "c"]);
        assert_eq!(list[1].value, toml::Value::String("x;y".into()));
        assert!(Override::parse_list("  ").unwrap().is_empty());
        for bad in ["a", "=3", "a=", "a=[1, 2", "a=1 2"] {
            let e = Override::parse(bad).unwrap_err();
            assert!(e.contains('`'), "{bad}: {e}");
        }
        // Applied, a parsed assignment is the same override as one built in code.
        let parsed = parse_text(
            "v.toml",
            MINI,
            &Override::parse_list("segments.body.dry_mass_kg=12.5").unwrap(),
        )
        .unwrap();
        assert_eq!(parsed.file.segments["body"].dry_mass_kg, Some(12.5));
    }

    #[test]
    fn unknown_key_names_its_line() {
        let text = MINI.replace("dry_mass_kg = 10.0", "dry_mass_kg = 10.0\ndry_mas = 3.0");
        let e = parse_text("v.toml", &text, &[]).unwrap_err();
        let e = &e.0[0];
        assert_eq!(e.line, Some(12), "{e}");
        assert!(e.message.contains("unknown field `dry_mas`"), "{e}");
    }

    #[test]
    fn overrides_change_only_what_they_name() {
        let base = parse_text("v.toml", MINI, &[]).unwrap().file;
        let changed = parse_text(
            "v.toml",
            MINI,
            &[Override::new("segments.body.dry_mass_kg", 12.5)],
        )
        .unwrap()
        .file;
        assert_eq!(changed.segments["body"].dry_mass_kg, Some(12.5));
        assert_eq!(base.segments["body"].dry_mass_kg, Some(10.0));
        assert_eq!(
            toml::to_string(&base.initial).unwrap(),
            toml::to_string(&changed.initial).unwrap()
        );
    }

    #[test]
    fn bad_overrides_are_refused_with_their_key() {
        let e = parse_text(
            "v.toml",
            MINI,
            &[Override::new("segmentz.body.dry_mass_kg", 1.0)],
        )
        .unwrap_err();
        assert_eq!(e.0[0].key.as_deref(), Some("segmentz.body.dry_mass_kg"));
        let e = parse_text(
            "v.toml",
            MINI,
            &[Override::new("segments.body.dry_mas", 1.0)],
        )
        .unwrap_err();
        assert!(e.0[0].message.contains("dry_mas"), "{}", e.0[0]);
        let e = parse_text(
            "v.toml",
            MINI,
            &[Override::new("segments.body.dry_mass_kg", "heavy")],
        )
        .unwrap_err();
        assert!(e.0[0].message.contains("invalid type"), "{}", e.0[0]);
    }
}
