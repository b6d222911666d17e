//! Reading lines of samples: what a reconstruction does for a plane's sheet
//! rows, the sample type and the density's source decided once for them.

use super::{Samples, Volume};
use crate::num::Num;

impl Volume<'_> {
    /// `acc[i] += w * density(first + i * stride)` for every `i` (all
    /// indices in range), with the sample type decided once for the line.
    #[cfg(test)]
    pub(crate) fn add_line<N: Num>(
        &self,
        first: usize,
        stride: usize,
        w: N,
        acc: &mut [N],
        sat: &mut u32,
    ) {
        let n = acc.len();
        self.add_lines((first, stride, 0), w, Lines::new(acc, n, 1, n), sat);
    }

    /// `acc[i] = density(first + i * stride)` ([`Volume::set_lines`]).
    #[cfg(test)]
    pub(crate) fn set_line<N: Num>(
        &self,
        first: usize,
        stride: usize,
        acc: &mut [N],
        sat: &mut u32,
    ) {
        let n = acc.len();
        self.set_lines((first, stride, 0), Lines::new(acc, n, 1, n), sat);
    }

    /// For every line `k` of `lines`, `line[i] += w * density(first + k *
    /// next + i * stride)` (all indices in range), with the sample type
    /// decided once for all of them. Its own function: inlined into the
    /// reconstruction, the loop's registers spill (a sixth more
    /// instructions per sample on a Cortex-M4).
    #[inline(never)]
    pub(crate) fn add_lines<N: Num>(
        &self,
        at: (usize, usize, usize),
        w: N,
        lines: Lines<'_, N>,
        sat: &mut u32,
    ) {
        self.each_density(at, lines, sat, |a, d, sat| *a = a.mul_add(d, w, sat));
    }

    /// For every line `k`, `line[i] = density(first + k * next + i *
    /// stride)`: what [`Volume::add_lines`] leaves in cleared samples with
    /// a weight of one (every density lies in `[0, 1]`, where `0 + d · 1 =
    /// d` exactly in every numeric type), without the multiply-add and the
    /// read of the line — `fast`'s planes, which read one slice at weight
    /// one.
    #[inline(never)]
    pub(crate) fn set_lines<N: Num>(
        &self,
        at: (usize, usize, usize),
        lines: Lines<'_, N>,
        sat: &mut u32,
    ) {
        self.each_density(at, lines, sat, |a, d, _| *a = d);
    }

    /// `put(line[i], density(first + k * next + i * stride))` for every
    /// line `k` and sample `i`, the sample type and the density's source
    /// decided once for all the lines.
    #[inline(always)]
    fn each_density<N: Num>(
        &self,
        (first, stride, next): (usize, usize, usize),
        lines: Lines<'_, N>,
        sat: &mut u32,
        put: impl Fn(&mut N, N, &mut u32) + Copy,
    ) {
        // A strided line reads through the table: one sample at a time, a
        // load is cheaper than the window's division (4 instructions a
        // sample against 11; the MNI head from above: 1.17x at two threads).
        if let Some(t) = self.table::<N>() {
            // A line along memory computes each entry instead — the
            // expression the table holds, so the same value — in vector
            // registers, where a table's load is one sample at a time.
            // (Bare metal has no vector unit, and flash is its budget.)
            if stride == 1 && !cfg!(target_os = "none") {
                let top = (t.len() - 1) as f32;
                let window = |v: f32| N::from_unit(self.window_f32(v));
                let unorm = |v: f32| N::from_unit(v / top);
                return match (self.samples, self.windowed()) {
                    (Samples::U8(s), true) => lines.each(first, next, sat, |f, row, sat| {
                        along(s, (f, row, sat), put, |v| window(v.into()))
                    }),
                    (Samples::U8(s), false) => lines.each(first, next, sat, |f, row, sat| {
                        along(s, (f, row, sat), put, |v| unorm(v.into()))
                    }),
                    (Samples::U16(s), true) => lines.each(first, next, sat, |f, row, sat| {
                        along(s, (f, row, sat), put, |v| window(v.into()))
                    }),
                    (Samples::U16(s), false) => lines.each(first, next, sat, |f, row, sat| {
                        along(s, (f, row, sat), put, |v| unorm(v.into()))
                    }),
                    (Samples::F32(_), _) => {}
                };
            }
            // A table of the type's full length reads without an index test,
            // and its entries are densities (`Volume::with_densities`
            // checked every one against the window's).
            let full8 = t.get(..256).and_then(|t| <&[f32; 256]>::try_from(t).ok());
            let full16 = t
                .get(..65536)
                .and_then(|t| <&[f32; 65536]>::try_from(t).ok());
            match (self.samples, full8, full16) {
                (Samples::U8(s), Some(t), _) => {
                    return lines.each(first, next, sat, |f, row, sat| {
                        line(s, (f, stride), row, sat, put, |v, _| {
                            N::from_unit(t[v as usize])
                        })
                    })
                }
                (Samples::U16(s), _, Some(t)) => {
                    return lines.each(first, next, sat, |f, row, sat| {
                        line(s, (f, stride), row, sat, put, |v, _| {
                            N::from_unit(t[v as usize])
                        })
                    })
                }
                _ => {}
            }
        }
        let win = |v: f32, sat: &mut u32| N::from_f32(self.window_f32(v), sat);
        let windowed = self.windowed();
        lines.each(first, next, sat, |f, row, sat| {
            let at = (f, stride);
            match self.samples {
                Samples::U8(s) if windowed => {
                    line(s, at, row, sat, put, |v, sat| win(v.into(), sat))
                }
                Samples::U16(s) if windowed => {
                    line(s, at, row, sat, put, |v, sat| win(v.into(), sat))
                }
                Samples::U8(s) => line(s, at, row, sat, put, |v, _| N::from_unorm8(v)),
                Samples::U16(s) => line(s, at, row, sat, put, |v, _| N::from_unorm16(v)),
                Samples::F32(s) => line(s, at, row, sat, put, win),
            }
        })
    }
}

/// Lines of samples in a caller's buffer: `count` lines of `len` samples,
/// line `k` from `buf[k * pitch]` (lines past the buffer's end are left
/// out).
pub(crate) struct Lines<'b, N> {
    buf: &'b mut [N],
    len: usize,
    count: usize,
    pitch: usize,
}

impl<'b, N> Lines<'b, N> {
    pub fn new(buf: &'b mut [N], len: usize, count: usize, pitch: usize) -> Self {
        Lines {
            buf,
            len,
            count,
            pitch,
        }
    }

    /// `f(first + k * next, line k, sat)` for every line.
    #[inline(always)]
    fn each(
        self,
        first: usize,
        next: usize,
        sat: &mut u32,
        mut f: impl FnMut(usize, &mut [N], &mut u32),
    ) {
        let rows = self.buf.chunks_mut(self.pitch.max(1)).take(self.count);
        for (k, row) in rows.enumerate() {
            if let Some(row) = row.get_mut(..self.len) {
                f(first.wrapping_add(k.wrapping_mul(next)), row, sat);
            }
        }
    }
}

/// `put(acc[i], density(s[first + i]))` (a density of 0 past the end): a
/// line along memory.
#[inline(always)]
fn along<N: Num, T: Copy>(
    s: &[T],
    (first, acc, sat): (usize, &mut [N], &mut u32),
    put: impl Fn(&mut N, N, &mut u32),
    density: impl Fn(T) -> N,
) {
    let within = s.get(first..).unwrap_or(&[]);
    let n = within.len().min(acc.len());
    let (head, tail) = acc.split_at_mut(n);
    for (a, &v) in head.iter_mut().zip(&within[..n]) {
        put(a, density(v), sat);
    }
    tail.iter_mut().for_each(|a| put(a, N::ZERO, sat));
}

/// `put(acc[i], density(s[first + i * stride]))` (a density of 0 past the
/// end).
#[inline(always)]
fn line<N: Num, T: Copy>(
    s: &[T],
    (first, stride): (usize, usize),
    acc: &mut [N],
    sat: &mut u32,
    put: impl Fn(&mut N, N, &mut u32),
    density: impl Fn(T, &mut u32) -> N,
) {
    let step = match core::num::NonZeroUsize::new(stride) {
        Some(step) if !cfg!(target_os = "none") => step,
        // A zero stride, and bare metal, where flash is the budget: the
        // loop that tests every index (the same sums).
        _ => {
            for (i, a) in acc.iter_mut().enumerate() {
                let d = s
                    .get(first + i * stride)
                    .map_or(N::ZERO, |&v| density(v, sat));
                put(a, d, sat);
            }
            return;
        }
    };
    // The samples within the volume first, then the zeros past its end.
    let within = s.get(first..).unwrap_or(&[]);
    // (Without a division where the whole line lies inside, as the lines
    // of a reconstruction do: an integer division takes tens of cycles,
    // a short line a few per sample.)
    let n = match acc.len().checked_sub(1).map(|k| k.checked_mul(step.get())) {
        Some(Some(last)) if last < within.len() => acc.len(),
        _ => within.len().div_ceil(step.get()).min(acc.len()),
    };
    let (head, tail) = acc.split_at_mut(n);
    // Eight samples a step, one index test for the eight (their last
    // index, 8k + 7 steps, is below n steps: inside), then one at a time:
    // the loop's own instructions once per eight samples.
    let s = step.get();
    let (mut done, mut at) = (0, 0);
    for q in head.chunks_exact_mut(8) {
        let Some(v) = within.get(at..).and_then(|w| w.get(..=7 * s)) else {
            break;
        };
        for (k, o) in q.iter_mut().enumerate() {
            put(o, density(v[k * s], sat), sat);
        }
        (done, at) = (done + 8, at + 8 * s);
    }
    for (i, a) in head
        .get_mut(done..)
        .unwrap_or_default()
        .iter_mut()
        .enumerate()
    {
        let Some(&v) = within.get(at + i * s) else {
            break;
        };
        put(a, density(v, sat), sat);
    }
    tail.iter_mut().for_each(|a| put(a, N::ZERO, sat));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Error, Mismatch};

    /// A line by steps equals the loop that tests every index: the reads
    /// past the end add zero (`0 * w`, which is NaN for an infinite
    /// weight), for any start, stride (zero too) and length.
    #[test]
    fn lines_read_like_the_indexed_loop() {
        use crate::num::Q16;
        fn indexed<N: Num>(s: &[u8], first: usize, stride: usize, w: N, acc: &mut [N]) {
            for (i, a) in acc.iter_mut().enumerate() {
                let d = s
                    .get(first + i * stride)
                    .map_or(N::ZERO, |&v| N::from_unorm8(v));
                *a = a.mul_add(d, w, &mut 0);
            }
        }
        fn case<N: Num>(bits: &mut impl Iterator<Item = u32>, w: N) {
            let mut next = |m: u32| bits.next().unwrap_or(0) % m;
            let mut all = [0u8; 300];
            all.iter_mut().for_each(|v| *v = next(256) as u8);
            let samples = &all[..1 + next(300) as usize];
            let (first, stride, len) = (next(320) as usize, next(9) as usize, next(80) as usize);
            let mut a = [N::ZERO; 80];
            for (i, v) in a.iter_mut().enumerate() {
                *v = N::from_f32(i as f32 * 0.01, &mut 0);
            }
            let mut b = a;
            indexed(samples, first, stride, w, &mut a[..len]);
            let add = |a: &mut N, d: N, sat: &mut u32| *a = a.mul_add(d, w, sat);
            line(
                samples,
                (first, stride),
                &mut b[..len],
                &mut 0,
                add,
                |v, _| N::from_unorm8(v),
            );
            #[allow(clippy::eq_op)] // NaN is the one value unequal to itself
            let same = a.iter().zip(&b).all(|(x, y)| x == y || (x != x && y != y));
            assert!(same, "{} first {first} stride {stride} len {len}", N::NAME);
        }
        let mut bits = crate::testing::xorshift(0x1234_5679);
        for k in 0..3000 {
            case::<f32>(&mut bits, [0.75, f32::INFINITY, -2.5][k % 3]);
            case::<Q16>(&mut bits, Q16::from_f32(0.75, &mut 0));
        }
    }

    /// Reading through the density table gives every reader's values bit
    /// for bit, for every numeric type, with and without a window (fails
    /// when an entry is off by one unit: checked).
    #[test]
    fn density_tables_read_the_same_values() {
        use crate::num::{Fast32, Q16};
        fn same<N: Num>(plain: Volume, table: &[f32]) {
            let fast = plain.with_densities(table).unwrap();
            let w = N::from_f32(0.75, &mut 0);
            for first in (0..plain.dims()[0]).step_by(256) {
                let (mut a, mut b) = ([N::ZERO; 256], [N::ZERO; 256]);
                // Contiguous and strided lines read through the table: the
                // chunk's first half contiguously, its odd samples strided
                // (all within the chunk).
                plain.add_line(first, 1, w, &mut a[..128], &mut 0);
                fast.add_line(first, 1, w, &mut b[..128], &mut 0);
                plain.add_line(first + 1, 2, w, &mut a[128..], &mut 0);
                fast.add_line(first + 1, 2, w, &mut b[128..], &mut 0);
                for (i, (a, b)) in a.iter().zip(&b).enumerate() {
                    let (x, y) = (
                        plain.density_at::<N>(first + i, &mut 0),
                        fast.density_at(first + i, &mut 0),
                    );
                    assert!(x == y && a == b, "{} sample {}", N::NAME, first + i);
                }
                // Lines at once read what each line reads alone, and
                // leave the buffer between them as it was.
                for (vol, step) in [(plain, 1), (fast, 1), (fast, 2)] {
                    let mut m = [N::ONE; 3 * 40];
                    vol.add_lines((first, step, 7), w, Lines::new(&mut m, 33, 3, 40), &mut 0);
                    for (k, m) in m.chunks(40).enumerate() {
                        let mut one = [N::ONE; 33];
                        vol.add_line(first + 7 * k, step, w, &mut one, &mut 0);
                        let bits = |v: &N| v.to_f32().to_bits();
                        assert!(m[..33].iter().map(bits).eq(one.iter().map(bits)));
                        assert!(m[33..].iter().all(|&v| v == N::ONE));
                    }
                }
                // A weight of one into cleared samples: `set_line` writes
                // what `add_line` adds, bit for bit (past the end too).
                for (vol, step) in [(plain, 1), (plain, 2), (fast, 1), (fast, 3)] {
                    let (mut c, mut d) = ([N::ZERO; 128], [N::ZERO; 128]);
                    vol.add_line(first, step, N::ONE, &mut c, &mut 0);
                    vol.set_line(first, step, &mut d, &mut 0);
                    let bits = |v: &N| v.to_f32().to_bits();
                    let same = c.iter().zip(&d).all(|(x, y)| bits(x) == bits(y));
                    assert!(same, "{} first {first} step {step}", N::NAME);
                }
            }
        }
        fn all(plain: Volume) {
            let mut table = [0f32; 1 << 16];
            let table = &mut table[..plain.densities_len()];
            plain.fill_densities(table).unwrap();
            same::<f32>(plain, table);
            same::<f64>(plain, table);
            same::<Q16>(plain, table);
            same::<Fast32>(plain, table);
        }
        static WORDS: [u16; 1 << 16] = {
            let mut a = [0; 1 << 16];
            let mut i = 0;
            while i < a.len() {
                a[i] = i as u16;
                i += 1;
            }
            a
        };
        let bytes: [u8; 256] = core::array::from_fn(|i| i as u8);
        let v8 = Volume::new(Samples::U8(&bytes), [256, 1, 1]).unwrap();
        let v16 = Volume::new(Samples::U16(&WORDS), [1 << 16, 1, 1]).unwrap();
        all(v8);
        all(v16);
        #[cfg(feature = "integer-window")]
        {
            all(v8.with_window(17.0, 203.5).unwrap());
            all(v16.with_window(-3.0, 1021.0).unwrap());
            // Densities that round to -0 below the window: 0, not -0.
            all(v8.with_window(1e-30, 3e38).unwrap());
        }
        // A table of another window, a short one, and a window set after
        // the table.
        let mut table = [0f32; 256];
        v8.fill_densities(&mut table).unwrap();
        table[77] = f32::from_bits(table[77].to_bits() + 1);
        assert_eq!(
            v8.with_densities(&table).unwrap_err(),
            Error::Mismatch(Mismatch::DensitiesAndVolume)
        );
        assert!(matches!(
            v8.with_densities(&table[..255]).unwrap_err(),
            Error::BufferTooSmall {
                needed: 256,
                got: 255,
                ..
            }
        ));
        v8.fill_densities(&mut table).unwrap();
        #[cfg(feature = "integer-window")]
        assert!(v8
            .with_densities(&table)
            .unwrap()
            .with_window(0.0, 100.0)
            .unwrap()
            .table
            .is_none());
    }
}
