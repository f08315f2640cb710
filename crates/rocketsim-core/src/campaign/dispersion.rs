//! Dispersions: per declared value (by its dotted key), a distribution about its nominal,
//! drawn for run `k` of a campaign from the master seed and `k` alone.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Deserialize;

use crate::error::{InputError, InputErrors};
use crate::model::{Override, Vehicle};

/// A distribution of one value about its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// centre + σ·N(0, 1).
    Normal {
        /// Standard deviation.
        sigma: f64,
    },
    /// centre + U(−half_width, half_width).
    Uniform {
        /// Half the width of the interval.
        half_width: f64,
    },
    /// centre + σ·N(0, 1) drawn again until within ±`limit_sigma`·σ.
    TruncatedNormal {
        /// Standard deviation of the untruncated normal.
        sigma: f64,
        /// Where it is cut, in σ.
        limit_sigma: f64,
    },
}

/// One dispersed value.
#[derive(Debug, Clone, PartialEq)]
pub struct Dispersion {
    /// The value's dotted key (an override key of the vehicle file).
    pub key: String,
    /// The centre: the declared `mean`, else the vehicle's nominal value.
    pub centre: f64,
    /// Its distribution.
    pub distribution: Distribution,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    #[serde(default)]
    dispersions: indexmap::IndexMap<String, DispersionSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DispersionSpec {
    dist: String,
    #[serde(default)]
    mean: Option<f64>,
    #[serde(default)]
    sigma: Option<f64>,
    #[serde(default)]
    half_width: Option<f64>,
    #[serde(default)]
    limit_sigma: Option<f64>,
}

/// The nominal value at `key` (a number, or an element `[i]` of an array) in the vehicle's
/// declaration `root` (serialised with its defaults).
fn nominal(root: &toml::Value, key: &str) -> Option<f64> {
    let mut at = root;
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.strip_suffix(']')?.parse::<usize>().ok()),
            None => (part, None),
        };
        at = match at {
            toml::Value::Table(t) => t.get(name)?,
            // Arrays of named tables by name (`sequence.stage2_cutoff.at_s`).
            toml::Value::Array(a) => a
                .iter()
                .find(|e| e.get("name").and_then(|n| n.as_str()) == Some(name))?,
            _ => return None,
        };
        if let Some(i) = index {
            at = at.as_array()?.get(i)?;
        }
    }
    match at {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Reads the `[dispersions]` of a campaign file (`name` for messages) against the vehicle:
/// every key must name a number the vehicle declares (or defaults).
pub fn parse_dispersions(
    name: &str,
    text: &str,
    v: &Vehicle,
) -> Result<Vec<Dispersion>, InputErrors> {
    let line_of = |key: &str| text.lines().position(|l| l.contains(key)).map(|i| i + 1);
    let file: CampaignFile = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
        let mut err = InputError::new(name, e.message().to_string());
        if let Some(l) = line {
            err = err.at_line(l);
        }
        InputErrors(vec![err])
    })?;
    let mut out = Vec::new();
    let mut errors = Vec::new();
    let spec = toml::Value::try_from(&v.spec).ok();
    // The values the keys hold must also be ones the loader takes back: all of them in one
    // build, and key by key (to name the one refused) only if that fails. A build per key was
    // a quarter of a second at every campaign's start.
    let nominals: Vec<Override> = file
        .dispersions
        .keys()
        .filter_map(|key| {
            let nom = spec.as_ref().and_then(|root| nominal(root, key))?;
            Some(Override::new(key.as_str(), nom))
        })
        .collect();
    let all_take_back = v.with_overrides(&nominals).is_ok();
    for (key, d) in &file.dispersions {
        let k = format!("dispersions.\"{key}\"");
        let mut err = |msg: String| {
            let mut e = InputError::new(name, msg).with_key(&k);
            if let Some(l) = line_of(key) {
                e = e.at_line(l);
            }
            errors.push(e);
        };
        let Some(nom) = spec.as_ref().and_then(|root| nominal(root, key)) else {
            err(format!(
                "`{key}` is not a number of vehicle `{}`: a dispersion names a declared value by its dotted key (e.g. engines.core_1.thrust_scale, segments.payload.dry_mass_kg, sequence.stage1_separation.at_s)",
                v.name
            ));
            continue;
        };
        if !all_take_back && let Err(e) = v.with_overrides(&[Override::new(key.as_str(), nom)]) {
            err(format!("`{key}` cannot be overridden: {e}"));
            continue;
        }
        let positive = |x: Option<f64>, what: &str| -> Result<f64, String> {
            match x {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => Err(format!("{what} must be a positive number (got {x})")),
                None => Err(format!("a `{}` dispersion needs `{what}`", d.dist)),
            }
        };
        let dist = match d.dist.as_str() {
            "normal" => positive(d.sigma, "sigma").map(|sigma| Distribution::Normal { sigma }),
            "uniform" => positive(d.half_width, "half_width")
                .map(|half_width| Distribution::Uniform { half_width }),
            "truncated-normal" => positive(d.sigma, "sigma").and_then(|sigma| {
                positive(Some(d.limit_sigma.unwrap_or(3.0)), "limit_sigma")
                    .map(|limit_sigma| Distribution::TruncatedNormal { sigma, limit_sigma })
            }),
            other => Err(format!(
                "unknown distribution `{other}`: one of normal, uniform, truncated-normal"
            )),
        };
        match dist {
            Ok(distribution) => out.push(Dispersion {
                key: key.clone(),
                centre: d.mean.unwrap_or(nom),
                distribution,
            }),
            Err(m) => err(m),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(InputErrors(errors))
    }
}

/// splitmix64: spreads a counter over 64 bits (seeds from (seed, run) pairs).
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `run`'s own random streams (its IMU noise), from the master seed.
pub fn run_seed(master: u64, run: u64) -> u64 {
    mix(mix(master) ^ run)
}

/// The values of run `run`: one per dispersion, in order, from the master seed and the run's
/// index alone (a ChaCha8 stream per run).
pub fn draw(dispersions: &[Dispersion], master: u64, run: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(mix(master));
    rng.set_stream(run);
    dispersions
        .iter()
        .map(|d| {
            let dev = match d.distribution {
                Distribution::Normal { sigma } => sigma * rng.sample::<f64, _>(StandardNormal),
                Distribution::Uniform { half_width } => {
                    half_width * (2.0 * rng.random::<f64>() - 1.0)
                }
                Distribution::TruncatedNormal { sigma, limit_sigma } => loop {
                    let x: f64 = rng.sample(StandardNormal);
                    if x.abs() <= limit_sigma {
                        break sigma * x;
                    }
                },
            };
            d.centre + dev
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(distribution: Distribution) -> Vec<Dispersion> {
        vec![Dispersion {
            key: "x".into(),
            centre: 10.0,
            distribution,
        }]
    }

    #[test]
    fn the_draws_have_the_declared_moments_and_bounds() {
        let n = 20_000u64;
        let sample = |d: &[Dispersion]| -> Vec<f64> { (0..n).map(|k| draw(d, 3, k)[0]).collect() };
        let moments = |x: &[f64]| {
            let m = x.iter().sum::<f64>() / x.len() as f64;
            let v = x.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / (x.len() - 1) as f64;
            (m, v.sqrt())
        };
        // Normal: mean within 4 standard errors, σ within 4 of its standard errors (σ/√(2n)).
        let x = sample(&one(Distribution::Normal { sigma: 2.0 }));
        let (m, s) = moments(&x);
        let se = 2.0 / (n as f64).sqrt();
        assert!((m - 10.0).abs() < 4.0 * se, "{m}");
        assert!((s - 2.0).abs() < 4.0 * 2.0 / (2.0 * n as f64).sqrt(), "{s}");
        // Uniform ±1: inside, σ = 1/√3.
        let x = sample(&one(Distribution::Uniform { half_width: 1.0 }));
        assert!(x.iter().all(|v| (9.0..=11.0).contains(v)));
        let (_, s) = moments(&x);
        assert!((s - 1.0 / 3f64.sqrt()).abs() < 0.01, "{s}");
        // Truncated at 1σ: inside, and σ of the truncated normal √(1 − 2φ(1)/(2Φ(1) − 1)).
        let x = sample(&one(Distribution::TruncatedNormal {
            sigma: 1.0,
            limit_sigma: 1.0,
        }));
        assert!(x.iter().all(|v| (9.0..=11.0).contains(v)));
        let phi1 = (-0.5f64).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let want = (1.0 - 2.0 * phi1 / 0.682_689_492_137_086).sqrt();
        let (_, s) = moments(&x);
        assert!((s - want).abs() < 0.01, "{s} vs {want}");
    }

    #[test]
    fn a_run_draws_the_same_values_alone_and_different_runs_differ() {
        let d = one(Distribution::Normal { sigma: 1.0 });
        assert_eq!(draw(&d, 11, 17), draw(&d, 11, 17));
        assert_ne!(draw(&d, 11, 17), draw(&d, 11, 18));
        assert_ne!(draw(&d, 11, 17), draw(&d, 12, 17));
        assert_ne!(run_seed(11, 17), run_seed(11, 18));
    }
}
