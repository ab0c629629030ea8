//! `key=value` options for environments (`--option k=v` on the CLI).

use super::EnvError;

/// Options given to an environment constructor. Each constructor `take`s the
/// keys it knows and calls [`EnvOptions::finish`], which rejects the rest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnvOptions {
    pairs: Vec<(String, String)>,
}

impl EnvOptions {
    /// No options.
    pub fn new() -> Self {
        Self::default()
    }

    /// Parses `["k=v", …]`.
    pub fn parse<S: AsRef<str>>(items: &[S]) -> Result<Self, EnvError> {
        let mut pairs = Vec::new();
        for item in items {
            let item = item.as_ref();
            let Some((k, v)) = item.split_once('=') else {
                return Err(EnvError::BadOption {
                    env: String::new(),
                    message: format!("'{item}' is not key=value"),
                });
            };
            pairs.push((k.trim().to_string(), v.trim().to_string()));
        }
        Ok(EnvOptions { pairs })
    }

    /// Adds an option (builder style).
    /// The remaining pairs, in order (for envs that pass them on, like the
    /// Python bridge's `gym.make` keyword arguments).
    pub fn into_pairs(self) -> Vec<(String, String)> {
        self.pairs
    }

    pub fn with(mut self, key: &str, value: impl ToString) -> Self {
        self.pairs.push((key.to_string(), value.to_string()));
        self
    }

    /// Removes `key` and parses its value with `parse`; the last occurrence wins.
    pub fn take<T>(
        &mut self,
        env: &str,
        key: &str,
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<Option<T>, EnvError> {
        let mut found = None;
        let mut rest = Vec::with_capacity(self.pairs.len());
        for (k, v) in self.pairs.drain(..) {
            if k == key {
                found = Some(v)
            } else {
                rest.push((k, v))
            }
        }
        self.pairs = rest;
        match found {
            None => Ok(None),
            Some(v) => parse(&v).map(Some).ok_or_else(|| EnvError::BadOption {
                env: env.to_string(),
                message: format!("cannot parse {key}={v}"),
            }),
        }
    }

    /// A boolean option (`true/false/1/0/on/off`).
    pub fn take_bool(&mut self, env: &str, key: &str, default: bool) -> Result<bool, EnvError> {
        Ok(self
            .take(env, key, |v| match v {
                "true" | "1" | "on" | "yes" => Some(true),
                "false" | "0" | "off" | "no" => Some(false),
                _ => None,
            })?
            .unwrap_or(default))
    }

    /// A finite float option.
    pub fn take_f64(&mut self, env: &str, key: &str, default: f64) -> Result<f64, EnvError> {
        Ok(self
            .take(env, key, |v| {
                v.parse::<f64>().ok().filter(|x| x.is_finite())
            })?
            .unwrap_or(default))
    }

    /// An unsigned integer option.
    pub fn take_u64(&mut self, env: &str, key: &str, default: u64) -> Result<u64, EnvError> {
        Ok(self
            .take(env, key, |v| v.parse::<u64>().ok())?
            .unwrap_or(default))
    }

    /// Errors if any option was not taken, naming it and the known keys.
    pub fn finish(self, env: &str, known: &[&str]) -> Result<(), EnvError> {
        match self.pairs.first() {
            None => Ok(()),
            Some((k, _)) => Err(EnvError::BadOption {
                env: env.to_string(),
                message: format!(
                    "unknown option '{k}' (known: {})",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            }),
        }
    }
}
