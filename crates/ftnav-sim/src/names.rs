//! Names of the library's enumerations on the command line, in configuration and in
//! results, and reading them back: [`by_name`] and its error [`UnknownName`], shared by the
//! `FromStr` implementations of the workspace's named types (masks, worlds,
//! architectures, presets, …). A leaf: it imports nothing of the crate.

use thiserror::Error;

/// A name that is none of the allowed ones.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("unknown {what} `{name}`; valid: {}", valid.join(", "))]
pub struct UnknownName {
    /// What was named (for example `mask` or `architecture`).
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The allowed names.
    pub valid: &'static [&'static str],
}

/// The value of `all` whose name in `names` (the same order) is `name`, or an
/// [`UnknownName`] for `what` listing `names`.
pub fn by_name<T: Copy>(
    what: &'static str,
    names: &'static [&'static str],
    all: &[T],
    name: &str,
) -> Result<T, UnknownName> {
    debug_assert_eq!(names.len(), all.len());
    names
        .iter()
        .position(|n| *n == name)
        .map(|i| all[i])
        .ok_or_else(|| UnknownName {
            what,
            name: name.to_string(),
            valid: names,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_name_and_lists_the_valid_ones_otherwise() {
        const NAMES: [&str; 2] = ["a", "b"];
        assert_eq!(by_name("letter", &NAMES, &[1, 2], "b"), Ok(2));
        let e = by_name("letter", &NAMES, &[1, 2], "c").unwrap_err();
        assert_eq!(e.to_string(), "unknown letter `c`; valid: a, b");
    }
}
