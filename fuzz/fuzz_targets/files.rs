//! Every volume-file reader on arbitrary bytes: the first byte picks the
//! format (by extension, as the CLI does); the rest is the file. A detached
//! header (`.nhdr`, `.mhd`, `.hdr`) finds its data file next to it, written
//! from the same bytes. Anything but a clear error or a volume is a bug.
#![no_main]

mod common;

use hisplat_host::files::{load, Kind, RawSpec};
use libfuzzer_sys::fuzz_target;

const EXTENSIONS: [&str; 8] = ["nii", "nii.gz", "hdr", "nrrd", "nhdr", "mhd", "mha", "npy"];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    // Companion data files a detached header may name.
    for name in ["v.raw", "v.img", "v.raw.gz", "vol.raw", "vol_detached.raw"] {
        common::scratch(name, rest);
    }
    let ext = EXTENSIONS[pick as usize % (EXTENSIONS.len() + 1) % EXTENSIONS.len()];
    if pick as usize % (EXTENSIONS.len() + 1) == EXTENSIONS.len() {
        // Raw samples with explicit dimensions, from the next bytes.
        let d = |i: usize| rest.get(i).map_or(1, |&b| b as usize % 9 + 1);
        let spec = RawSpec {
            dims: [d(0), d(1), d(2)],
            kind: [Kind::U8, Kind::I16, Kind::U16, Kind::F32, Kind::F64][d(3) % 5],
            big_endian: d(4) % 2 == 0,
            spacing: [1.0; 3],
        };
        let path = common::scratch("v.bin", rest);
        if let Ok(v) = load(&path, Some(spec)) {
            let _ = v.volume(None);
        }
        return;
    }
    let path = common::scratch(&format!("v.{ext}"), rest);
    if let Ok(v) = load(&path, None) {
        // A volume that loads also converts to densities and a view.
        let _ = v.volume(None);
        let _ = v.densities(None);
    }
});
