//! The text headers of NRRD (`key: value`) and MetaImage (`key = value`).

use std::path::Path;

use super::{fail, Res};

/// `key: value` (NRRD) or `key = value` (MetaImage) header fields.
pub(super) fn fields<'a>(text: &'a str, sep: &str) -> Vec<(String, &'a str)> {
    text.lines()
        .filter_map(|l| l.split_once(sep))
        .map(|(k, v)| (k.trim().to_lowercase(), v.trim()))
        .collect()
}

pub(super) fn get<'a>(f: &[(String, &'a str)], key: &str) -> Option<&'a str> {
    f.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
}

pub(super) fn numbers<T: std::str::FromStr>(path: &Path, key: &str, v: &str) -> Res<Vec<T>> {
    v.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<T>()
                .or_else(|_| fail(path, format!("`{key}` has a malformed number `{s}`")))
        })
        .collect()
}

pub(super) fn three<T: Copy>(path: &Path, key: &str, v: Vec<T>) -> Res<[T; 3]> {
    if v.len() != 3 {
        return fail(
            path,
            format!("`{key}` needs 3 values (3D volumes only), has {}", v.len()),
        );
    }
    Ok([v[0], v[1], v[2]])
}
