//! Where a volume's samples live: in memory, or mapped from their file
//! (out-of-core: the pages a render touches are read on demand by the
//! kernel and can be dropped again, so a volume larger than the memory
//! budget renders without being read whole).

use std::fs::File;
use std::ops::Deref;
use std::path::Path;

use bytemuck::Pod;
use memmap2::Mmap;

use crate::error::Error;

/// Samples of type `T`: owned, or a view into a file mapping.
pub enum Store<T> {
    /// Read or converted into memory.
    Owned(Vec<T>),
    /// Mapped from a file: `len` samples from byte `offset`.
    Mapped {
        /// The read-only mapping of the whole file.
        map: Mmap,
        /// Where the samples start in the file (a multiple of `T`'s size).
        offset: usize,
        /// Samples.
        len: usize,
    },
}

impl<T: Pod> Store<T> {
    /// Maps `len` samples of `path` from byte `offset`, or `None` when they
    /// cannot be viewed in place (misaligned for `T`, or past the file's
    /// end): the caller reads them instead.
    pub fn map(path: &Path, offset: u64, len: usize) -> Result<Option<Self>, Error> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        // Safety: the mapping is read-only and private to this process; the
        // file changing underneath (truncated or rewritten by another
        // program during a render) is the one hazard, as for every reader
        // that maps its input (VTK's and ITK's raw readers do). The samples
        // are plain integers: any bits are a valid value.
        let map = unsafe { Mmap::map(&file) }.map_err(|e| Error::io(path, e))?;
        let size = std::mem::size_of::<T>();
        let (Ok(offset), Some(bytes)) = (usize::try_from(offset), len.checked_mul(size)) else {
            return Ok(None);
        };
        let fits = offset
            .checked_add(bytes)
            .is_some_and(|end| end <= map.len());
        // The mapping starts on a page: the samples are aligned when their
        // offset is.
        if !fits || offset % std::mem::align_of::<T>() != 0 {
            return Ok(None);
        }
        Ok(Some(Store::Mapped { map, offset, len }))
    }

    /// Whether the samples are mapped from their file.
    pub fn is_mapped(&self) -> bool {
        matches!(self, Store::Mapped { .. })
    }
}

impl<T: Pod> Deref for Store<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        match self {
            Store::Owned(v) => v,
            Store::Mapped { map, offset, len } => {
                let bytes = &map[*offset..*offset + *len * std::mem::size_of::<T>()];
                bytemuck::cast_slice(bytes)
            }
        }
    }
}

impl<T> From<Vec<T>> for Store<T> {
    fn from(v: Vec<T>) -> Self {
        Store::Owned(v)
    }
}

impl<T> FromIterator<T> for Store<T> {
    fn from_iter<I: IntoIterator<Item = T>>(it: I) -> Self {
        Store::Owned(it.into_iter().collect())
    }
}

/// A copy in memory (a mapped store is read into one).
impl<T: Pod> Clone for Store<T> {
    fn clone(&self) -> Self {
        Store::Owned(self.to_vec())
    }
}

impl<T: Pod + PartialEq> PartialEq for Store<T> {
    fn eq(&self, o: &Self) -> bool {
        **self == **o
    }
}

impl<T: Pod> std::fmt::Debug for Store<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let how = if self.is_mapped() { "mapped" } else { "owned" };
        write!(f, "{} {how} samples", self.len())
    }
}

/// Decompresses exactly `bytes` bytes of `stream` (from `path`) into a
/// temporary file and returns what `map` makes of it (a mapping of it: a
/// compressed volume larger than the memory budget). The file is made in
/// the system's temporary folder (`TMPDIR`, else `/tmp`) and removed as
/// soon as `map` returns: a mapping keeps its pages until it is dropped,
/// and only a process killed while decompressing leaves the file behind.
pub fn spooled<R>(
    path: &Path,
    stream: impl std::io::Read,
    bytes: u64,
    map: impl FnOnce(&Path) -> Result<R, Error>,
) -> Result<R, Error> {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = std::env::temp_dir().join(format!("hisplat-{}-{k}.spool", std::process::id()));
    let written = (|| {
        let mut out = std::io::BufWriter::new(File::create(&tmp)?);
        let got = std::io::copy(&mut stream.take(bytes + 1), &mut out)?;
        // Flushed into the page cache the mapping reads; no need to sync.
        out.into_inner().map_err(|e| e.into_error())?;
        Ok::<_, std::io::Error>(got)
    })();
    let result = match written {
        Ok(got) if got == bytes => map(&tmp),
        Ok(got) => Err(Error::format(
            path,
            format!("compressed data hold {got} bytes, but the header describes {bytes}"),
        )),
        Err(e) => Err(Error::io(&tmp, e)),
    };
    let _ = std::fs::remove_file(&tmp);
    result
}
