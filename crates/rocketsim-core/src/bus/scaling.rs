//! Fixed-point scaling of a physical quantity into a raw field of a bus word or frame
//! (DESIGN.md §8: "fixed-point scaling declared once").
//!
//! A quantity is declared once as a [`FixedPoint`] (its LSB in the quantity's unit, signed or
//! not, and its width in bits, 1..=16) and both ends of the bus use that one declaration, so
//! that the resolution and range a message really has are the ones the simulation sees: the
//! quantity arrives rounded to its LSB and clipped to its range.

use serde::{Deserialize, Serialize};

/// `x.round()`, the nearest whole number with halves away from zero (−0.0 for −0.5 < x < 0,
/// NaN and ±∞ as they are), to the bit, without the library call that `f64::round` is on the
/// baseline x86-64 target: every bus word, IMU count and wire time of a flight is rounded.
#[inline]
pub fn round_half_away(x: f64) -> f64 {
    // From 2^52 on every double is whole (and ±∞, NaN fail the test): they are their own
    // rounding. Below it the truncation and the fraction x − t are exact.
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        let f = x - t;
        if f >= 0.5 {
            t + 1.0
        } else if f <= -0.5 {
            t - 1.0
        } else {
            t.copysign(x)
        }
    } else {
        x
    }
}

/// Why a value could not be scaled, or a declaration is not valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScalingError {
    /// The LSB is not a finite positive number.
    #[error("lsb = {lsb}: must be finite and > 0 (the quantity's unit per count)")]
    LsbNotPositive {
        /// The LSB given.
        lsb: f64,
    },
    /// The width is not 1..=16 bits.
    #[error("bits = {bits}: valid is 1..=16")]
    BitsOutOfRange {
        /// The width given.
        bits: u8,
    },
    /// The value to encode is NaN, which no raw value stands for.
    #[error("cannot encode NaN")]
    NotANumber,
}

/// A raw field and whether the value had to be clipped to the range to fit it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Encoded {
    /// The raw field in the low `bits` bits (two's complement if signed); higher bits zero.
    pub raw: u16,
    /// The value rounded to an LSB was outside the range and was replaced by the nearest end.
    pub saturated: bool,
}

/// A quantity's fixed-point declaration: physical value = raw count · `lsb`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct FixedPoint {
    /// Value of one count, in the quantity's unit (e.g. deg, m); finite and > 0.
    pub lsb: f64,
    /// Two's complement (true) or unsigned (false).
    pub signed: bool,
    /// Width of the field, 1..=16 bits.
    pub bits: u8,
}

impl FixedPoint {
    /// Checks the declaration.
    pub fn validate(&self) -> Result<(), ScalingError> {
        if !(self.lsb > 0.0 && self.lsb.is_finite()) {
            return Err(ScalingError::LsbNotPositive { lsb: self.lsb });
        }
        if !(1..=16).contains(&self.bits) {
            return Err(ScalingError::BitsOutOfRange { bits: self.bits });
        }
        Ok(())
    }

    /// The smallest and largest raw counts, for a valid declaration.
    fn count_range(&self) -> (i32, i32) {
        let bits = u32::from(self.bits.clamp(1, 16));
        if self.signed {
            (-(1 << (bits - 1)), (1 << (bits - 1)) - 1)
        } else {
            (0, (1 << bits) - 1)
        }
    }

    /// The smallest and largest representable values, in the quantity's unit: unsigned
    /// 0..=(2^bits − 1)·lsb, signed −2^(bits−1)·lsb..=(2^(bits−1) − 1)·lsb. An invalid
    /// declaration (see [`FixedPoint::validate`]) gives NaN for both.
    pub fn range(&self) -> (f64, f64) {
        if self.validate().is_err() {
            return (f64::NAN, f64::NAN);
        }
        let (lo, hi) = self.count_range();
        (f64::from(lo) * self.lsb, f64::from(hi) * self.lsb)
    }

    /// The raw field for `value`: rounded to the nearest LSB (halves away from zero), then
    /// clipped to the range, which `saturated` reports (±∞ saturate). Refuses NaN and an
    /// invalid declaration.
    pub fn encode(&self, value: f64) -> Result<Encoded, ScalingError> {
        self.validate()?;
        if value.is_nan() {
            return Err(ScalingError::NotANumber);
        }
        let (lo, hi) = self.count_range();
        // Compare as f64 before converting, so that huge values cannot wrap.
        let counts = round_half_away(value / self.lsb);
        let (count, saturated) = if counts < f64::from(lo) {
            (lo, true)
        } else if counts > f64::from(hi) {
            (hi, true)
        } else {
            (counts as i32, false)
        };
        let mask = self.mask();
        Ok(Encoded {
            raw: (count as u16) & mask,
            saturated,
        })
    }

    fn mask(&self) -> u16 {
        (u32::MAX >> (32 - u32::from(self.bits.clamp(1, 16)))) as u16
    }

    /// The value of a raw field, in the quantity's unit. Only the low `bits` bits are read
    /// (the others may belong to other fields of the same word); a signed field is
    /// sign-extended from bit `bits − 1`. An invalid declaration decodes to NaN.
    pub fn decode(&self, raw: u16) -> f64 {
        if self.validate().is_err() {
            return f64::NAN;
        }
        let bits = u32::from(self.bits);
        let field = u32::from(raw & self.mask());
        let count = if self.signed && (field >> (bits - 1)) & 1 == 1 {
            field as i32 - (1 << bits)
        } else {
            field as i32
        };
        f64::from(count) * self.lsb
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const ANGLE: FixedPoint = FixedPoint {
        lsb: 0.01,
        signed: true,
        bits: 12,
    };

    proptest! {
        #[test]
        fn round_half_away_is_f64_round_to_the_bit(bits in any::<u64>(), k in -2_000_000i64..2_000_000) {
            // Any double at all (NaN, ±∞, subnormals, huge), and the halves and their
            // neighbours, where a rounding goes wrong if it goes wrong anywhere.
            let half = k as f64 + 0.5;
            for x in [f64::from_bits(bits), half, -half, half.next_up(), half.next_down(), k as f64] {
                let (a, b) = (round_half_away(x), x.round());
                prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{x:e}: {a:e} vs {b:e}");
            }
        }
    }

    #[test]
    fn sign_extension_12_bit() {
        assert_eq!(ANGLE.decode(0x7FF), 2047.0 * 0.01);
        assert_eq!(ANGLE.decode(0x800), -2048.0 * 0.01);
        assert_eq!(ANGLE.decode(0xFFF), -0.01);
        // Bits above the field are not part of it.
        assert_eq!(ANGLE.decode(0xFFFF), -0.01);
        assert_eq!(ANGLE.decode(0xF001), 0.01);
        assert_eq!(ANGLE.encode(-0.01).unwrap().raw, 0xFFF);
        assert_eq!(ANGLE.range(), (-2048.0 * 0.01, 2047.0 * 0.01));
    }

    #[test]
    fn saturation_at_both_ends() {
        let (lo, hi) = ANGLE.range();
        let e = ANGLE.encode(100.0).unwrap();
        assert_eq!(
            e,
            Encoded {
                raw: 0x7FF,
                saturated: true
            }
        );
        assert_eq!(ANGLE.decode(e.raw), hi);
        let e = ANGLE.encode(f64::NEG_INFINITY).unwrap();
        assert_eq!(
            e,
            Encoded {
                raw: 0x800,
                saturated: true
            }
        );
        assert_eq!(ANGLE.decode(e.raw), lo);
        // Within half an LSB of an end rounds to it: not saturated.
        assert!(!ANGLE.encode(hi + 0.004).unwrap().saturated);
        assert!(ANGLE.encode(hi + 0.006).unwrap().saturated);

        let height = FixedPoint {
            lsb: 0.5,
            signed: false,
            bits: 16,
        };
        assert_eq!(height.range(), (0.0, 65535.0 * 0.5));
        assert_eq!(
            height.encode(-3.0).unwrap(),
            Encoded {
                raw: 0,
                saturated: true
            }
        );
        assert_eq!(
            height.encode(1e9).unwrap(),
            Encoded {
                raw: 0xFFFF,
                saturated: true
            }
        );
        assert_eq!(height.decode(0xFFFF), 32767.5);
    }

    #[test]
    fn nan_and_bad_declarations_are_refused() {
        assert_eq!(ANGLE.encode(f64::NAN), Err(ScalingError::NotANumber));
        for bad in [
            FixedPoint { lsb: 0.0, ..ANGLE },
            FixedPoint { lsb: -1.0, ..ANGLE },
            FixedPoint {
                lsb: f64::INFINITY,
                ..ANGLE
            },
            FixedPoint { bits: 0, ..ANGLE },
            FixedPoint { bits: 17, ..ANGLE },
        ] {
            assert!(bad.validate().is_err());
            assert!(bad.encode(1.0).is_err());
            assert!(bad.decode(1).is_nan());
            assert!(bad.range().0.is_nan());
        }
    }

    #[test]
    fn from_toml() {
        let fp: FixedPoint = toml::from_str("lsb = 0.01\nsigned = true\nbits = 12\n").unwrap();
        assert_eq!(fp, ANGLE);
        assert!(
            toml::from_str::<FixedPoint>("lsb = 0.01\nsigned = true\nbits = 12\nunit = 1\n")
                .is_err()
        );
    }

    fn declaration() -> impl Strategy<Value = FixedPoint> {
        (1e-6f64..1e3, any::<bool>(), 1u8..=16).prop_map(|(lsb, signed, bits)| FixedPoint {
            lsb,
            signed,
            bits,
        })
    }

    proptest! {
        #[test]
        fn resolution_is_the_lsb(fp in declaration(), t in 0.0f64..=1.0) {
            let (lo, hi) = fp.range();
            let x = lo + t * (hi - lo);
            let e = fp.encode(x).unwrap();
            prop_assert!(!e.saturated);
            prop_assert!(e.raw <= fp.mask());
            let err = (fp.decode(e.raw) - x).abs();
            prop_assert!(err <= fp.lsb * (0.5 + 1e-9), "x {} err {}", x, err);
        }

        #[test]
        fn raw_round_trip(fp in declaration(), raw in any::<u16>()) {
            let raw = raw & fp.mask();
            prop_assert_eq!(fp.encode(fp.decode(raw)).unwrap(), Encoded { raw, saturated: false });
        }

        #[test]
        fn never_panics(lsb in any::<f64>(), signed in any::<bool>(), bits in any::<u8>(),
                        value in any::<f64>(), raw in any::<u16>()) {
            let fp = FixedPoint { lsb, signed, bits };
            let _ = fp.range();
            let _ = fp.encode(value);
            let _ = fp.decode(raw);
        }
    }
}
