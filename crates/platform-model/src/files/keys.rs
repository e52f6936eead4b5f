//! The keys each format knows, and the warnings for the keys it does not.

use crate::error::ModelError;

use super::values::syntax;

/// Something the user should know about a file that is nevertheless valid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FileWarning {
    /// A key the format does not know: ignored, and likely a typo.
    #[error("unknown key `{key}` ignored (known: {})", .known.join(", "))]
    UnknownKey {
        /// Path of the key, e.g. `home.rotaton` or `pair[1].angels`.
        key: String,
        /// The keys known at that level.
        known: Vec<&'static str>,
    },
}

/// The keys a file format knows, for the unknown-key warnings.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Keys {
    /// A value (number, string, array of numbers): its content is not looked into.
    Value,
    /// A table with these keys.
    Table(&'static [(&'static str, Keys)]),
    /// An array of tables (`[[pair]]`) each with these keys.
    Tables(&'static [(&'static str, Keys)]),
}

/// A [`ModelError::MissingKey`] turned into [`ModelError::MisplacedKey`] when a key of the same
/// name stands at another path of `text` (e.g. `home` written after a `[extra]` header is
/// `extra.home`); any other error unchanged.
pub(crate) fn misplaced(e: ModelError, text: &str) -> ModelError {
    let ModelError::MissingKey { key, .. } = &e else {
        return e;
    };
    let Ok(table) = text.parse::<toml::Table>() else {
        return e;
    };
    let name = key.rsplit('.').next().unwrap_or(key);
    match find_key(&table, "", name, key) {
        Some(found) => ModelError::MisplacedKey {
            key: key.clone(),
            found,
        },
        None => e,
    }
}

/// What a failed parse of `text` as an `expected` file turns into: [`ModelError::WrongKind`] when
/// the file is plainly of another kind (its top-level keys tell), else [`misplaced`]'s answer.
pub(crate) fn diagnose_failure(e: ModelError, text: &str, expected: &'static str) -> ModelError {
    if let Ok(table) = text.parse::<toml::Table>() {
        let pairs = table.get("pair").and_then(|p| p.as_array());
        let pair_has = |k: &str| {
            pairs.is_some_and(|ps| {
                ps.iter()
                    .any(|p| p.as_table().is_some_and(|t| t.contains_key(k)))
            })
        };
        let found = if table.contains_key("base") && table.contains_key("platform") {
            Some(("robot", "it has `base` and `platform`"))
        } else if pair_has("poses") {
            Some(("measurement", "its `[[pair]]` blocks have `poses`"))
        } else if pair_has("angles") || pair_has("lengths") {
            Some((
                "protocol",
                "its `[[pair]]` blocks have `angles` or `lengths` and no `poses`",
            ))
        } else {
            None
        };
        if let Some((found, why)) = found
            && found != expected
        {
            return ModelError::WrongKind {
                expected,
                found,
                why,
            };
        }
    }
    misplaced(e, text)
}

/// The path of the first key called `name` below `table` whose path is not `except`.
fn find_key(table: &toml::Table, prefix: &str, name: &str, except: &str) -> Option<String> {
    for (k, v) in table {
        let path = format!("{prefix}{k}");
        if k == name && path != except {
            return Some(path);
        }
        if let Some(t) = v.as_table()
            && let Some(p) = find_key(t, &format!("{path}."), name, except)
        {
            return Some(p);
        }
    }
    None
}

/// One warning per key of `text` that is not in `known`.
pub(crate) fn unknown_keys(
    text: &str,
    known: &[(&'static str, Keys)],
) -> Result<Vec<FileWarning>, ModelError> {
    let table: toml::Table = text.parse().map_err(|e| syntax(e, text))?;
    let mut out = Vec::new();
    walk("", &table, known, &mut out);
    Ok(out)
}

fn walk(
    prefix: &str,
    table: &toml::Table,
    known: &[(&'static str, Keys)],
    out: &mut Vec<FileWarning>,
) {
    for (name, value) in table {
        let path = format!("{prefix}{name}");
        match known.iter().find(|(k, _)| k == name) {
            None => out.push(FileWarning::UnknownKey {
                key: path,
                known: known.iter().map(|(k, _)| *k).collect(),
            }),
            Some((_, Keys::Value)) => {}
            Some((_, Keys::Table(sub))) => {
                if let Some(t) = value.as_table() {
                    walk(&format!("{path}."), t, sub, out);
                }
            }
            Some((_, Keys::Tables(sub))) => {
                for (i, item) in value.as_array().into_iter().flatten().enumerate() {
                    if let Some(t) = item.as_table() {
                        walk(&format!("{path}[{i}]."), t, sub, out);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KNOWN: &[(&str, Keys)] = &[
        ("seed", Keys::Value),
        ("noise", Keys::Table(&[("kind", Keys::Value)])),
        ("pair", Keys::Tables(&[("angles", Keys::Value)])),
    ];

    #[test]
    fn unknown_keys_walk_nested_tables_and_arrays_of_tables() {
        let text = "seed = 1\nextra = 2\n[noise]\nkind = \"none\"\nknd = 1\n[[pair]]\nangles = [1]\n[[pair]]\nangels = [1]\n";
        let w = unknown_keys(text, KNOWN).unwrap();
        assert_eq!(
            w,
            [
                FileWarning::UnknownKey {
                    key: "extra".into(),
                    known: vec!["seed", "noise", "pair"]
                },
                FileWarning::UnknownKey {
                    key: "noise.knd".into(),
                    known: vec!["kind"]
                },
                FileWarning::UnknownKey {
                    key: "pair[1].angels".into(),
                    known: vec!["angles"]
                },
            ]
        );
        assert_eq!(
            w[0].to_string(),
            "unknown key `extra` ignored (known: seed, noise, pair)"
        );
    }
}
