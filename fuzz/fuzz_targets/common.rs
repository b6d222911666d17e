//! Shared by the targets: a scratch file per fuzzing process.

use std::path::PathBuf;

/// Writes `bytes` to `name` in this process's scratch directory.
pub fn scratch(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hisplat-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("scratch file");
    path
}
