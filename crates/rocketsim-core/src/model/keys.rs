//! Every value a vehicle declares, by the dotted key overrides, campaign files, `--set` and the
//! FMU's `overrides` name it with: listed, read one by one, and written back as TOML.

use super::Vehicle;
use super::load;
use crate::error::{InputError, InputErrors};

/// One declared value: its dotted key, its value (TOML) and the unit its name states.
#[derive(Debug, Clone, PartialEq)]
pub struct DeclaredKey {
    /// The dotted key (`engines.core_1.thrust_scale`, `sequence.stage2_cutoff.at_s`).
    pub key: String,
    /// Its value as declared (defaults filled in, overrides applied).
    pub value: toml::Value,
    /// The unit the key's suffix states (`_kg` → kg), if any.
    pub unit: Option<&'static str>,
}

impl Vehicle {
    /// The vehicle file as this vehicle flies it (overrides applied, defaults filled in), as
    /// a TOML table.
    fn declared(&self) -> Result<toml::Value, InputErrors> {
        toml::Value::try_from(&self.spec).map_err(|e| {
            InputErrors(vec![InputError::new(
                self.source.vehicle_name(),
                format!("cannot write the declaration back: {e}"),
            )])
        })
    }

    /// Every declared value by its dotted key, in the file's order of tables: elements of
    /// an array of tables by their `name` (`sequence.liftoff.at_s`), or by index without one.
    pub fn keys(&self) -> Result<Vec<DeclaredKey>, InputErrors> {
        let mut out = Vec::new();
        walk(&self.declared()?, "", &mut out);
        Ok(out)
    }

    /// The value of one dotted key; an unknown key's error lists the valid names at the level
    /// where it went wrong.
    pub fn get(&self, key: &str) -> Result<DeclaredKey, InputErrors> {
        let root = self.declared()?;
        let value = load::get_path(&root, key)
            .map_err(|m| InputErrors(vec![InputError::new("<key>", m).with_key(key)]))?;
        Ok(DeclaredKey {
            key: key.to_string(),
            value: value.clone(),
            unit: unit_of_key(key),
        })
    }

    /// The declaration as TOML text (overrides applied, defaults written out); its tables
    /// are named relative to the vehicle file's directory, as declared.
    pub fn to_toml(&self) -> Result<String, InputErrors> {
        let root = self.declared()?;
        toml::to_string(&root).map_err(|e| {
            InputErrors(vec![InputError::new(
                self.source.vehicle_name(),
                format!("cannot write the declaration back: {e}"),
            )])
        })
    }
}

/// The unit of a dotted key: its last name's suffix, or, for a tensor's components, whose
/// names carry none (`segments.core.dry_inertia_kg_m2.xx`), the tensor's. (Only those: a
/// part's own name may end like a unit, `engines.main_s.type`.)
pub(crate) fn unit_of_key(key: &str) -> Option<&'static str> {
    let mut names = key.rsplit('.');
    let last = names.next().unwrap_or(key);
    crate::units::unit_of(last).or_else(|| {
        let component = ["xx", "yy", "zz", "xy", "xz", "yz"].contains(&last);
        component
            .then(|| crate::units::unit_of(names.next()?))
            .flatten()
    })
}

fn walk(v: &toml::Value, prefix: &str, out: &mut Vec<DeclaredKey>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                walk(v, &join(k), out);
            }
        }
        toml::Value::Array(a) if !a.is_empty() && a.iter().all(toml::Value::is_table) => {
            for (i, e) in a.iter().enumerate() {
                let here = match e.get("name").and_then(toml::Value::as_str) {
                    Some(n) => format!("{prefix}.{n}"),
                    None => format!("{prefix}[{i}]"),
                };
                walk(e, &here, out);
            }
        }
        leaf => out.push(DeclaredKey {
            key: prefix.to_string(),
            value: leaf.clone(),
            unit: unit_of_key(prefix),
        }),
    }
}
