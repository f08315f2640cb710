//! The messages on the buses as an interface control document (ICD) declares them: each
//! message's name, where it goes (RT, subaddress, direction; or the 458 message id), how often,
//! and its fields (word, bits, scale, unit, signedness).
//!
//! A message carries one typed payload ([`PayloadKind`]): its values have fixed meanings and
//! an order (its *slots*: an IMU's Δv then Δθ, a servo controller's δy, δz per engine...).
//! The network hands a message the payload's values in that order, in SI units, and gets the
//! words to send; the receiver gets the values back from the words. One declaration encodes
//! and decodes, so the two ends cannot disagree, and the recorder decodes with it too
//! (`bus_decoded.csv`).
//!
//! A vehicle that declares no messages gets [`default_layout`]s: the layout rocketsim had
//! before ICDs could be declared, from `[scaling]`.

use crate::bus::scaling::FixedPoint;

/// What a message carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PayloadKind {
    /// An IMU's velocity and angle increments (RT→BC): `dv_x`, `dv_y`, `dv_z` (m/s),
    /// `dtheta_x`, `dtheta_y`, `dtheta_z` (rad).
    ImuIncrements,
    /// A servo controller's swing-angle commands (BC→RT): `ENGINE_dy`, `ENGINE_dz` (rad) per
    /// engine it drives.
    ServoCommands,
    /// A servo controller's measured swing angles (RT→BC), fields as the commands'.
    ServoMeasured,
    /// The sequencer's discretes (BC→RT, sent when the sequence commands): `event` (the
    /// event's number) and `actions` (bits: 1 ignite, 2 cut-off, 4 release, 8 separate).
    Sequencer,
    /// The 458 frame to the boosters: `height` (m), then `ENGINE_dy`, `ENGINE_dz` (rad) per
    /// engine it carries.
    BoosterCommands,
}

/// The physical dimension of a slot, which fixes the units a field may be declared in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// m/s.
    Velocity,
    /// rad.
    Angle,
    /// m.
    Length,
    /// A pure number (a count, a set of bits).
    Count,
}

impl Dimension {
    /// The units a field of this dimension may be declared in, with their size in SI.
    pub fn units(&self) -> &'static [(&'static str, f64)] {
        match self {
            Dimension::Velocity => &[("m/s", 1.0), ("ft/s", 0.3048)],
            Dimension::Angle => &[
                ("rad", 1.0),
                ("mrad", 1e-3),
                ("urad", 1e-6),
                ("deg", std::f64::consts::PI / 180.0),
            ],
            Dimension::Length => &[("m", 1.0), ("km", 1e3), ("ft", 0.3048)],
            Dimension::Count => &[("1", 1.0)],
        }
    }

    /// The SI size of `unit`, if it is one of this dimension's.
    pub fn to_si(&self, unit: &str) -> Option<f64> {
        self.units()
            .iter()
            .find(|(u, _)| *u == unit)
            .map(|(_, f)| *f)
    }
}

impl PayloadKind {
    /// The names the vehicle file uses, in the order of the variants.
    pub const NAMES: [&'static str; 5] = [
        "imu-increments",
        "servo-commands",
        "servo-measured",
        "sequencer",
        "booster-commands",
    ];

    /// From its name.
    pub fn parse(s: &str) -> Option<PayloadKind> {
        Some(match s {
            "imu-increments" => PayloadKind::ImuIncrements,
            "servo-commands" => PayloadKind::ServoCommands,
            "servo-measured" => PayloadKind::ServoMeasured,
            "sequencer" => PayloadKind::Sequencer,
            "booster-commands" => PayloadKind::BoosterCommands,
            _ => return None,
        })
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        Self::NAMES[*self as usize]
    }

    /// Whether the RT sends it (RT→BC); else the BC (or the computer on the 458 link) does.
    pub fn rt_transmits(&self) -> bool {
        matches!(
            self,
            PayloadKind::ImuIncrements | PayloadKind::ServoMeasured
        )
    }

    /// The slots of its payload in order, each a field name and its dimension, for the
    /// engines `engines` (names) of a servo controller or the 458 link.
    pub fn slots(&self, engines: &[String]) -> Vec<(String, Dimension)> {
        let per_engine = || {
            engines.iter().flat_map(|e| {
                [
                    (format!("{e}_dy"), Dimension::Angle),
                    (format!("{e}_dz"), Dimension::Angle),
                ]
            })
        };
        match self {
            PayloadKind::ImuIncrements => ["dv_x", "dv_y", "dv_z"]
                .iter()
                .map(|n| (n.to_string(), Dimension::Velocity))
                .chain(
                    ["dtheta_x", "dtheta_y", "dtheta_z"]
                        .iter()
                        .map(|n| (n.to_string(), Dimension::Angle)),
                )
                .collect(),
            PayloadKind::ServoCommands | PayloadKind::ServoMeasured => per_engine().collect(),
            PayloadKind::Sequencer => vec![
                ("event".into(), Dimension::Count),
                ("actions".into(), Dimension::Count),
            ],
            PayloadKind::BoosterCommands => std::iter::once(("height".into(), Dimension::Length))
                .chain(per_engine())
                .collect(),
        }
    }
}

/// One field of a message: a slot's value, scaled, in some bits of one word.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldDecl {
    /// Its name (the slot's).
    pub name: String,
    /// Index into the payload's slots.
    pub slot: usize,
    /// The data word it is in, 0-based (458: the payload's 16-bit big-endian words).
    pub word: usize,
    /// Its least significant bit in the word, 0..=15 (its width is the scale's `bits`).
    pub shift: u8,
    /// Its scaling, `lsb` in `unit`.
    pub scale: FixedPoint,
    /// The unit of its value as declared.
    pub unit: String,
    /// The size of one `unit` in SI.
    pub unit_si: f64,
}

/// One declared message.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MessageDecl {
    /// Its name (the ICD's).
    pub name: String,
    /// What it carries.
    pub kind: PayloadKind,
    /// The terminal it goes to or comes from (index into the bus's terminals); 0 on a 458
    /// link.
    pub terminal: usize,
    /// Subaddress (1553B, 1..=30) or message id (458).
    pub subaddress: u8,
    /// Data words.
    pub words: usize,
    /// Its fields, in no particular order.
    pub fields: Vec<FieldDecl>,
    /// Sent every this many minor frames...
    pub every: usize,
    /// ...starting with minor frame `offset` (the sequencer's goes when the sequence
    /// commands, whatever these say).
    pub offset: usize,
}

impl MessageDecl {
    /// Whether it is due in minor frame `n` of the major frame.
    pub fn due_in(&self, n: usize) -> bool {
        n >= self.offset && (n - self.offset).is_multiple_of(self.every.max(1))
    }

    /// The words for the payload's `values` (SI, in slot order): each field's value rounded
    /// to its LSB and saturated at its range; a NaN value's field is sent as zero.
    pub fn encode(&self, values: &[f64]) -> Vec<u16> {
        let mut words = Vec::new();
        self.encode_into(values, &mut words);
        words
    }

    /// [`MessageDecl::encode`] into `words` (cleared first), so that the bus's every cycle
    /// reuses one buffer.
    pub fn encode_into(&self, values: &[f64], words: &mut Vec<u16>) {
        words.clear();
        words.resize(self.words, 0);
        for f in &self.fields {
            let x = values.get(f.slot).copied().unwrap_or(f64::NAN) / f.unit_si;
            let raw = f.scale.encode(x).map_or(0, |e| e.raw);
            if let Some(w) = words.get_mut(f.word) {
                *w |= raw << f.shift;
            }
        }
    }

    /// The payload's values (SI, in slot order, `n_slots` of them) from the words; a slot no
    /// field carries is zero.
    pub fn decode(&self, words: &[u16], n_slots: usize) -> Vec<f64> {
        let mut values = Vec::new();
        self.decode_into(words, n_slots, &mut values);
        values
    }

    /// [`MessageDecl::decode`] into `values` (cleared first).
    pub fn decode_into(&self, words: &[u16], n_slots: usize, values: &mut Vec<f64>) {
        values.clear();
        values.resize(n_slots, 0.0);
        for f in &self.fields {
            if let (Some(v), Some(&w)) = (values.get_mut(f.slot), words.get(f.word)) {
                *v = f.scale.decode(w >> f.shift) * f.unit_si;
            }
        }
    }

    /// The words of the message from its fields' values in their declared units, in the
    /// order of [`MessageDecl::fields`] (a value that cannot be encoded, NaN, is sent as 0;
    /// one beyond the field's range saturates). This is the flight software's side of the
    /// codec: it gives each field as the ICD states it.
    pub fn encode_field_values(&self, values: &[f64], words: &mut Vec<u16>) {
        words.clear();
        words.resize(self.words, 0);
        for (f, x) in self.fields.iter().zip(values) {
            let raw = f.scale.encode(*x).map_or(0, |e| e.raw);
            if let Some(w) = words.get_mut(f.word) {
                *w |= raw << f.shift;
            }
        }
    }

    /// The fields' values in their declared units, in the order of [`MessageDecl::fields`],
    /// from the message's words (a field whose word is missing reads NaN).
    pub fn decode_field_values(&self, words: &[u16], values: &mut Vec<f64>) {
        values.clear();
        values.extend(self.fields.iter().map(|f| {
            words
                .get(f.word)
                .map_or(f64::NAN, |&w| f.scale.decode(w >> f.shift))
        }));
    }

    /// Each field with its value in its declared unit, from the words, in word then bit
    /// order.
    pub fn decode_fields(&self, words: &[u16]) -> Vec<(&FieldDecl, f64)> {
        let mut fields: Vec<&FieldDecl> = self.fields.iter().collect();
        fields.sort_by_key(|f| (f.word, std::cmp::Reverse(f.shift)));
        fields
            .into_iter()
            .filter_map(|f| Some((f, f.scale.decode(*words.get(f.word)? >> f.shift))))
            .collect()
    }
}

impl FieldDecl {
    /// Its value `value` (a whole number of LSBs, in its unit) as a decimal with as many
    /// places as the LSB has (`0.1959` for 1959 counts of 1e-4, not the product's
    /// `0.19590000000000002`).
    pub fn format(&self, value: f64) -> String {
        let lsb = self.scale.lsb;
        let places = (0..=15)
            .find(|&d| {
                let x = lsb * 10f64.powi(d);
                (x - x.round()).abs() <= 1e-9 * x.max(1.0)
            })
            .unwrap_or(15);
        format!("{value:.*}", places as usize)
    }
}

/// The layout of `kind` for `engines` when no message is declared: one 16-bit word per slot
/// in slot order, each value in SI with its quantity's `[scaling]` (the sequencer's
/// discretes unsigned counts).
pub fn default_layout(
    kind: PayloadKind,
    engines: &[String],
    scale_of: impl Fn(Dimension) -> FixedPoint,
) -> Vec<FieldDecl> {
    kind.slots(engines)
        .into_iter()
        .enumerate()
        .map(|(k, (name, dim))| FieldDecl {
            name,
            slot: k,
            word: k,
            shift: 0,
            scale: match dim {
                Dimension::Count => FixedPoint {
                    lsb: 1.0,
                    signed: false,
                    bits: 16,
                },
                d => scale_of(d),
            },
            unit: dim.units()[0].0.to_string(),
            unit_si: 1.0,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(name: &str, slot: usize, word: usize, shift: u8, bits: u8, lsb: f64) -> FieldDecl {
        FieldDecl {
            name: name.into(),
            slot,
            word,
            shift,
            scale: FixedPoint {
                lsb,
                signed: true,
                bits,
            },
            unit: "deg".into(),
            unit_si: std::f64::consts::PI / 180.0,
        }
    }

    #[test]
    fn two_fields_share_a_word_and_each_decodes_to_its_own_value() {
        // δy in the high byte, δz in the low byte of one word, 0.1° per count.
        let m = MessageDecl {
            name: "packed".into(),
            kind: PayloadKind::ServoCommands,
            terminal: 0,
            subaddress: 2,
            words: 1,
            fields: vec![
                field("e_dy", 0, 0, 8, 8, 0.1),
                field("e_dz", 1, 0, 0, 8, 0.1),
            ],
            every: 1,
            offset: 0,
        };
        let deg = std::f64::consts::PI / 180.0;
        let w = m.encode(&[1.25 * deg, -0.3 * deg]);
        // 1.25° → 13 counts (halves away from zero: 12.5 → 13) = 0x0D; −0.3° → −3 = 0xFD.
        assert_eq!(w, vec![0x0DFD]);
        let back = m.decode(&w, 2);
        assert!((back[0] - 1.3 * deg).abs() < 1e-15 && (back[1] + 0.3 * deg).abs() < 1e-15);
        let fields = m.decode_fields(&w);
        assert_eq!(fields[0].0.name, "e_dy");
        assert_eq!(fields[0].0.format(fields[0].1), "1.3");
        assert_eq!(fields[1].0.format(fields[1].1), "-0.3");
        // Saturation stays inside the field: it cannot spill into its neighbour.
        assert_eq!(m.encode(&[1e3 * deg, 0.0]), vec![0x7F00]);
    }

    #[test]
    fn every_kind_name_parses_to_the_kind_it_indexes() {
        for (k, name) in PayloadKind::NAMES.iter().enumerate() {
            assert_eq!(PayloadKind::parse(name).map(|p| p as usize), Some(k));
        }
    }
}
