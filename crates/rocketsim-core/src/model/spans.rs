//! Lines of dotted keys in a TOML text, so that every error can name its line.

use std::collections::HashMap;

use toml::de::{DeTable, DeValue};

/// Maps dotted keys (`engines.core_1.thrust_scale`, `sequence[2].at_s`) to byte spans.
///
/// The index is built when first asked for: a file that builds without an error or a warning
/// never needs it, and building it is a second parse of the file (a third of a start-up).
#[derive(Debug, Clone, Default)]
pub struct SpanIndex {
    text: String,
    index: std::sync::OnceLock<Index>,
}

#[derive(Debug, Clone, Default)]
struct Index {
    spans: Vec<(String, std::ops::Range<usize>)>,
    by_key: HashMap<String, usize>,
    line_starts: Vec<usize>,
}

impl SpanIndex {
    /// Indexes a TOML text (an unparsable text gives an empty index).
    pub fn new(text: &str) -> Self {
        SpanIndex {
            text: text.to_string(),
            index: std::sync::OnceLock::new(),
        }
    }

    fn index(&self) -> &Index {
        self.index.get_or_init(|| Index::new(&self.text))
    }

    /// 1-based line of a byte offset.
    pub fn line_of_offset(&self, offset: usize) -> usize {
        self.index().line_of_offset(offset)
    }

    /// Line of a dotted key, or of its nearest declared ancestor.
    pub fn line_of(&self, key: &str) -> Option<usize> {
        self.index().line_of(key)
    }

    /// The deepest key whose span holds the offset.
    pub fn key_at(&self, offset: usize) -> Option<&str> {
        self.index().key_at(offset)
    }
}

impl Index {
    fn new(text: &str) -> Self {
        let mut index = Index {
            line_starts: std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
            ..Default::default()
        };
        if let Ok(table) = DeTable::parse(text) {
            index.walk_table("", table.get_ref());
        }
        index
    }

    fn push(&mut self, key: String, span: std::ops::Range<usize>) {
        self.by_key.insert(key.clone(), self.spans.len());
        self.spans.push((key, span));
    }

    fn walk_table(&mut self, prefix: &str, table: &DeTable<'_>) {
        for (k, v) in table.iter() {
            let key = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            // From the key to the end of its value, so that an error spanning only the value
            // (a wrong type) still finds its key; lines are taken from the start, the key's.
            let (ks, vs) = (k.span(), v.span());
            let end = if vs.start >= ks.start {
                vs.end.max(ks.end)
            } else {
                ks.end
            };
            self.push(key.clone(), ks.start..end);
            self.walk_value(&key, v.get_ref(), vs);
        }
    }

    fn walk_value(&mut self, key: &str, v: &DeValue<'_>, span: std::ops::Range<usize>) {
        match v {
            DeValue::Table(t) => self.walk_table(key, t),
            DeValue::Array(a) => {
                for (i, item) in a.iter().enumerate() {
                    let k = format!("{key}[{i}]");
                    self.push(k.clone(), item.span());
                    self.walk_value(&k, item.get_ref(), item.span());
                }
            }
            _ => {
                let _ = span;
            }
        }
    }

    fn line_of_offset(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= offset).max(1)
    }

    fn line_of(&self, key: &str) -> Option<usize> {
        let mut k = key.to_string();
        loop {
            if let Some(&i) = self.by_key.get(&k) {
                return Some(self.line_of_offset(self.spans[i].1.start));
            }
            let cut = k.rfind(['.', '['])?;
            k.truncate(cut);
        }
    }

    fn key_at(&self, offset: usize) -> Option<&str> {
        self.spans
            .iter()
            .filter(|(_, s)| s.start <= offset && offset < s.end.max(s.start + 1))
            .max_by_key(|(k, _)| k.len())
            .map(|(k, _)| k.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_map_to_their_lines() {
        let text = "[vehicle]\nname = \"x\"\n\n[engines.e1]\nthrust_scale = 2.0\n\n[[sequence]]\nname = \"a\"\nat_s = 1.0\n";
        let idx = SpanIndex::new(text);
        assert_eq!(idx.line_of("vehicle.name"), Some(2));
        assert_eq!(idx.line_of("engines.e1.thrust_scale"), Some(5));
        assert_eq!(idx.line_of("sequence[0].at_s"), Some(9));
        // An undeclared key falls back to its parent's line.
        assert_eq!(idx.line_of("engines.e1.isp_scale"), Some(4));
    }
}
