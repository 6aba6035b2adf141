//! Fast text for the writers: reals as their shortest round-trip digits (ryu), integers by
//! itoa, Nastran's 16-character real, and runs of lines formatted in parallel chunks that are
//! written in order (the bytes are those of a sequential writer).

use std::io::Write;
use std::ops::Range;

/// Append `x`: the shortest digits that read back as `x` (`1.5`, `-0.001`, `1e21`).
pub(super) fn real(buf: &mut Vec<u8>, x: f64) {
    let mut b = ryu::Buffer::new();
    buf.extend_from_slice(b.format(x).as_bytes());
}

/// Append `x` to single precision: the shortest digits that read back as `x as f32` (unit
/// normals, where more digits say nothing).
pub(super) fn real32(buf: &mut Vec<u8>, x: f64) {
    let mut b = ryu::Buffer::new();
    buf.extend_from_slice(b.format(x as f32).as_bytes());
}

/// Append `n` in decimal.
pub(super) fn int(buf: &mut Vec<u8>, n: usize) {
    let mut b = itoa::Buffer::new();
    buf.extend_from_slice(b.format(n).as_bytes());
}

/// Append `ns` separated by spaces, and a newline.
pub(super) fn ints_line(buf: &mut Vec<u8>, ns: &[usize]) {
    ints_sep(buf, ns, b" ");
}

/// Append `ns` separated by `sep`, and a newline.
pub(super) fn ints_sep(buf: &mut Vec<u8>, ns: &[usize], sep: &[u8]) {
    for (k, &n) in ns.iter().enumerate() {
        if k > 0 {
            buf.extend_from_slice(sep);
        }
        int(buf, n);
    }
    buf.push(b'\n');
}

/// Append `p`'s coordinates separated by `sep`, and a newline.
pub(super) fn xyz_line(buf: &mut Vec<u8>, p: glam::DVec3, sep: &[u8]) {
    real(buf, p.x);
    buf.extend_from_slice(sep);
    real(buf, p.y);
    buf.extend_from_slice(sep);
    real(buf, p.z);
    buf.push(b'\n');
}

/// Append `n` left-aligned in a field of `width` characters (Nastran's fixed fields).
pub(super) fn int_field(buf: &mut Vec<u8>, n: usize, width: usize) {
    let start = buf.len();
    int(buf, n);
    let used = buf.len() - start;
    buf.resize(start + used.max(width), b' ');
}

/// Append `x` right-aligned in 16 characters with 10 significant digits, as `{:16.9E}`
/// writes it (`   7.000000000E1`), one digit fewer when a long exponent needs the room. The
/// digits are the shortest round-trip ones rounded half up, so the tenth may differ from the
/// exact expansion's in a tie.
pub(super) fn nastran16(buf: &mut Vec<u8>, x: f64) {
    let mut field = [b' '; 24];
    let len = sci(&mut field, x, 10);
    let len = if len > 16 { sci(&mut field, x, 9) } else { len };
    let pad = 16usize.saturating_sub(len);
    buf.extend(std::iter::repeat_n(b' ', pad));
    buf.extend_from_slice(&field[..len]);
}

/// Write `x` as `d.ddddE[-]e` with `sig` significant digits into `out`; its length.
fn sci(out: &mut [u8; 24], x: f64, sig: u32) -> usize {
    if !x.is_finite() {
        let s = format!("{x:.9E}");
        let n = s.len().min(24);
        out[..n].copy_from_slice(&s.as_bytes()[..n]);
        return n;
    }
    // the shortest digits: an integer `d` of `nd` digits and `x = d × 10^p`
    let mut b = ryu::Buffer::new();
    let s = b.format_finite(x).as_bytes();
    let (mut d, mut nd, mut frac, mut p, mut seen_dot, mut k) = (0u64, 0u32, 0i32, 0i32, false, 0);
    let neg = s.first() == Some(&b'-');
    if neg {
        k = 1;
    }
    while k < s.len() {
        match s[k] {
            c @ b'0'..=b'9' => {
                if d > 0 || c != b'0' {
                    d = d * 10 + (c - b'0') as u64;
                    nd += 1;
                }
                if seen_dot {
                    frac += 1;
                }
            }
            b'.' => seen_dot = true,
            b'e' | b'E' => {
                p = std::str::from_utf8(&s[k + 1..])
                    .ok()
                    .and_then(|e| e.parse().ok())
                    .unwrap_or(0);
                break;
            }
            _ => {}
        }
        k += 1;
    }
    p -= frac;
    let mut exp = if d == 0 { 0 } else { nd as i32 - 1 + p };
    // round to `sig` digits
    let mut m = d;
    if nd > sig {
        let q = 10u64.pow(nd - sig);
        let r = m % q;
        m /= q;
        if 2 * r >= q {
            m += 1;
        }
        if m == 10u64.pow(sig) {
            m /= 10;
            exp += 1;
        }
    } else if d > 0 {
        m *= 10u64.pow(sig - nd);
    }
    let mut digits = [b'0'; 20];
    let mut t = m;
    for i in (0..sig as usize).rev() {
        digits[i] = b'0' + (t % 10) as u8;
        t /= 10;
    }
    let mut n = 0;
    let mut put = |c: u8| {
        out[n] = c;
        n += 1;
    };
    if neg {
        put(b'-');
    }
    put(digits[0]);
    put(b'.');
    for &c in &digits[1..sig as usize] {
        put(c);
    }
    put(b'E');
    let mut e = itoa::Buffer::new();
    for &c in e.format(exp).as_bytes() {
        put(c);
    }
    n
}

/// A number a text array holds.
pub(super) trait Num: Copy + Send + Sync {
    fn put(self, buf: &mut Vec<u8>);
}

impl Num for f64 {
    fn put(self, buf: &mut Vec<u8>) {
        real(buf, self);
    }
}

macro_rules! int_num {
    ($($t:ty),*) => {$(
        impl Num for $t {
            fn put(self, buf: &mut Vec<u8>) {
                let mut b = itoa::Buffer::new();
                buf.extend_from_slice(b.format(self).as_bytes());
            }
        }
    )*};
}
int_num!(u8, i32, i64, usize);

/// Write `values` separated by spaces, `per_line` to a line (each line ends in a newline): read
/// in order, formatted in parallel chunks of whole lines, written in order.
pub(super) fn par_values<T: Num>(
    out: &mut dyn Write,
    mut values: impl Iterator<Item = T>,
    per_line: usize,
) -> std::io::Result<()> {
    use rayon::prelude::*;
    let chunk = per_line * (CHUNK / per_line).max(1);
    let window = 4 * rayon::current_num_threads().max(1);
    loop {
        let group: Vec<Vec<T>> = (0..window)
            .map(|_| values.by_ref().take(chunk).collect::<Vec<T>>())
            .take_while(|c| !c.is_empty())
            .collect();
        if group.is_empty() {
            return Ok(());
        }
        let texts: Vec<Vec<u8>> = group
            .par_iter()
            .map(|c| {
                let mut buf = Vec::with_capacity(24 * c.len());
                for (k, v) in c.iter().enumerate() {
                    v.put(&mut buf);
                    buf.push(if (k + 1) % per_line == 0 { b'\n' } else { b' ' });
                }
                buf
            })
            .collect();
        let last = group.last().map_or(0, |c| c.len());
        for t in &texts {
            out.write_all(t)?;
        }
        if last < chunk {
            return Ok(());
        }
    }
}

/// Items per chunk of [`par_lines`].
const CHUNK: usize = 16 * 1024;

/// Write items `0..n`, each appended to a buffer by `item`, formatted in parallel chunks a few
/// per thread at a time, written in order: memory stays a few chunks, not the whole file.
pub(super) fn par_lines(
    out: &mut dyn Write,
    n: usize,
    item: impl Fn(usize, &mut Vec<u8>) + Sync,
) -> std::io::Result<()> {
    use rayon::prelude::*;
    let chunks: Vec<Range<usize>> = (0..n)
        .step_by(CHUNK)
        .map(|a| a..(a + CHUNK).min(n))
        .collect();
    let window = 4 * rayon::current_num_threads().max(1);
    for group in chunks.chunks(window) {
        let texts: Vec<Vec<u8>> = group
            .par_iter()
            .map(|r| {
                let mut buf = Vec::with_capacity(64 * r.len());
                for i in r.clone() {
                    item(i, &mut buf);
                }
                buf
            })
            .collect();
        for t in texts {
            out.write_all(&t)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn n16(x: f64) -> String {
        let mut b = vec![];
        nastran16(&mut b, x);
        String::from_utf8(b).unwrap()
    }

    #[test]
    fn nastran16_is_std_e_format_in_16_columns() {
        for x in [
            0.0,
            70.0,
            -5.0,
            1.0 / 3.0,
            1e-7,
            -2.5e-12,
            123456.789,
            9.9999999999,
            1e300,
        ] {
            assert_eq!(n16(x), format!("{x:16.9E}"), "{x}");
        }
        // a long negative exponent keeps the field at 16 with one digit fewer
        let s = n16(-1.234567890123e-100);
        assert_eq!(s.len(), 16, "{s}");
        assert!((s.trim().parse::<f64>().unwrap() / -1.23456789e-100 - 1.0).abs() < 1e-8);
        // on random reals: read back within half a unit of the tenth digit, and as std's
        // digits but for rare ties
        let mut seed = 12345u64;
        let mut differ = 0;
        for _ in 0..20000 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let x = ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
                * 10f64.powi((seed % 13) as i32 - 4);
            let s = n16(x);
            assert_eq!(s.len(), 16, "{x}: {s}");
            let back: f64 = s.trim().parse().unwrap();
            assert!((back - x).abs() <= 5.0000001e-10 * x.abs(), "{x}: {s}");
            differ += usize::from(s != format!("{x:16.9E}"));
        }
        assert!(differ < 20, "{differ} of 20000 differ from std");
    }

    #[test]
    fn par_lines_keeps_the_order() {
        let mut out = vec![];
        par_lines(&mut out, 100_000, |i, b| {
            int(b, i);
            b.push(b'\n');
        })
        .unwrap();
        let want: String = (0..100_000).map(|i| format!("{i}\n")).collect();
        assert_eq!(String::from_utf8(out).unwrap(), want);
    }

    #[test]
    fn reals_read_back_exactly() {
        for x in [0.1, -1.0 / 3.0, 1e-300, 6.02e23, 0.0, 12345.678] {
            let mut b = vec![];
            real(&mut b, x);
            assert_eq!(std::str::from_utf8(&b).unwrap().parse::<f64>().unwrap(), x);
        }
    }
}
