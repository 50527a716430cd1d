//! Writing result files: atomically (a temporary file in the same directory, then rename),
//! so a reader never sees half a file.

use std::path::Path;

pub use jeffcott_sweep::write_atomic;

/// Write `value` as pretty JSON to `path` atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    write_atomic(path, text.as_bytes())
}

/// Create the output directory (and parents).
pub fn ensure_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create output directory {}: {e}", dir.display()))
}

/// A number as every CSV file of the command line writes it: the shortest decimal that
/// reads back as the same `f64` (bit for bit), in plain notation for decimal exponents
/// -5 ..= 15 (`2.31`, `0.5`, `-3`, `0.0001`, `123456`) and in scientific notation
/// otherwise (`1e-12`, `2.5e20`), as pandas, spreadsheets and Rust's `parse` read it.
/// Non-finite values are `NaN`, `inf`, `-inf`.
pub fn fmt_num(v: f64) -> String {
    let mut out = Vec::with_capacity(24);
    push_num(&mut out, v);
    String::from_utf8(out).expect("numbers are ASCII")
}

/// Append [`fmt_num`]`(v)` to `out`, without a temporary string and with one run of
/// Rust's shortest-digit generator (`{:e}`, whose digits are those `{}` prints), the plain
/// layout made from its digits and exponent (tested bit for bit against `{}`/`{:e}` in
/// `tests::matches_std_shortest`). Ryu, which is faster, was tried and dropped: on an
/// exact tie between two shortest candidates (`1 + 2^-17`, `278256965960893.625`) it takes
/// the even digit where Rust rounds half up, and every file must read as before.
pub fn push_num(out: &mut Vec<u8>, v: f64) {
    use std::io::Write;
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if v == 0.0 {
        // `-0` keeps the sign bit, so the round trip is exact.
        out.extend_from_slice(if v.is_sign_negative() { b"-0" } else { b"0" });
        return;
    }
    let start = out.len();
    write!(out, "{v:e}").expect("writing to a Vec");
    let e_at = start
        + out[start..]
            .iter()
            .position(|&b| b == b'e')
            .expect("{:e} has an exponent");
    let exp: i32 = std::str::from_utf8(&out[e_at + 1..])
        .ok()
        .and_then(|e| e.parse().ok())
        .expect("{:e}'s exponent is an integer");
    if !(-5..=15).contains(&exp) {
        return;
    }
    // d.ddd e exp -> plain: the digits without the point, placed by the exponent.
    let neg = out[start] == b'-';
    let mut digits = [0u8; 17];
    let mut nd = 0;
    for &b in &out[start + neg as usize..e_at] {
        if b != b'.' {
            digits[nd] = b;
            nd += 1;
        }
    }
    let digits = &digits[..nd];
    out.truncate(start + neg as usize);
    if exp < 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-exp - 1) as usize));
        out.extend_from_slice(digits);
    } else {
        let int = exp as usize + 1;
        if nd <= int {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', int - nd));
        } else {
            out.extend_from_slice(&digits[..int]);
            out.push(b'.');
            out.extend_from_slice(&digits[int..]);
        }
    }
}

/// A CSV file as bytes from a header and rows of numbers ([`fmt_num`]). The header goes
/// through the `csv` writer (quoted where a name needs it); a number never needs quoting,
/// so the rows are written directly, `,` between fields and `\n` after each record, as the
/// `csv` writer's defaults would.
pub fn csv_bytes(header: &[&str], rows: impl Iterator<Item = Vec<f64>>) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).map_err(|e| e.to_string())?;
    let mut out = w.into_inner().map_err(|e| e.to_string())?;
    for row in rows {
        for (j, &v) in row.iter().enumerate() {
            if j > 0 {
                out.push(b',');
            }
            push_num(&mut out, v);
        }
        out.push(b'\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::fmt_num;

    #[test]
    fn plain_shortest_forms() {
        for (v, want) in [
            (2.31, "2.31"),
            (1e-12, "1e-12"),
            (0.5, "0.5"),
            (-3.0, "-3"),
            (0.0, "0"),
            (-0.0, "-0"),
            (1e-5, "0.00001"),
            (1.5e-6, "1.5e-6"),
            (1e15, "1000000000000000"),
            (1e16, "1e16"),
            (123456.0, "123456"),
            (0.1 + 0.2, "0.30000000000000004"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (5e-324, "5e-324"),
            (f64::MAX, "1.7976931348623157e308"),
        ] {
            assert_eq!(fmt_num(v), want, "{v:e}");
        }
    }

    /// The format through Rust's own shortest printing (`{:e}` for the exponent, then `{}`
    /// or `{:e}`): what `fmt_num` wrote before it used Ryu.
    fn std_shortest(v: f64) -> String {
        if !v.is_finite() {
            return format!("{v}");
        }
        if v == 0.0 {
            return if v.is_sign_negative() { "-0" } else { "0" }.into();
        }
        let sci = format!("{v:e}");
        let exp: i32 = sci.rsplit_once('e').unwrap().1.parse().unwrap();
        if (-5..=15).contains(&exp) {
            format!("{v}")
        } else {
            sci
        }
    }

    /// Ryu's digits and layout against Rust's, on every decade's edges and on random bit
    /// patterns (every exponent, subnormals included), and the round trip.
    #[test]
    fn matches_std_shortest() {
        let mut cases = vec![f64::MIN_POSITIVE, 5e-324, f64::MAX, 0.1 + 0.2, 1.0 / 3.0];
        // Exact ties between two shortest candidates (Rust rounds them half up).
        cases.extend([
            1.0 + 2f64.powi(-17),
            278256965960893.625,
            1658206780088562.25,
        ]);
        for e in -320..=308 {
            let p = 10f64.powi(e);
            for v in [p, p.next_up(), p.next_down(), 9.5 * p, 1.5 * p, 123.456 * p] {
                cases.extend([v, -v]);
            }
        }
        // A fixed xorshift sequence of bit patterns.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for k in 0..400_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            if k % 2 == 0 {
                cases.push(f64::from_bits(x));
            } else {
                // Magnitudes 2^-40 .. 2^60, where the data lie and where ties begin.
                let e = 1023 - 40 + (x >> 52) % 100;
                cases.push(f64::from_bits((x & ((1 << 52) - 1)) | (e << 52)));
            }
        }
        for v in cases {
            let s = fmt_num(v);
            assert_eq!(s, std_shortest(v), "bits {:#x}", v.to_bits());
            if v.is_finite() {
                assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
            }
        }
    }

    #[test]
    fn csv_rows_as_the_csv_writer_writes_them() {
        let rows = vec![vec![0.0, -1.5e-7, 2.31], vec![f64::NAN, 1e16, -3.0]];
        let got = super::csv_bytes(&["t", "a b", "c,d"], rows.clone().into_iter()).unwrap();
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["t", "a b", "c,d"]).unwrap();
        for r in &rows {
            w.write_record(r.iter().map(|&v| std_shortest(v))).unwrap();
        }
        assert_eq!(
            String::from_utf8(got).unwrap(),
            String::from_utf8(w.into_inner().unwrap()).unwrap()
        );
    }
}
