//! The file's length unit and its stated tolerance, read from its text (truck applies neither):
//! millimetres per model unit, and the largest UNCERTAINTY_MEASURE_WITH_UNIT.

use std::collections::HashMap;

/// The largest length uncertainty the file states (`UNCERTAINTY_MEASURE_WITH_UNIT(
/// LENGTH_MEASURE(x), ...)`), in model units: CAD systems write their modelling tolerance
/// there, and edges lie within it (or a few times it) of their surfaces.
pub fn uncertainty(text: &str) -> Option<f64> {
    const KEY: &[u8] = b"UNCERTAINTY_MEASURE_WITH_UNIT";
    let b = text.as_bytes();
    let mut found: Option<f64> = None;
    let mut at = 0;
    while let Some(k) = b[at..].windows(KEY.len()).position(|w| w == KEY) {
        at += k + KEY.len();
        // `(LENGTH_MEASURE(x)`, blanks allowed; bytes, so a name in a code page cannot split
        let rest: Vec<u8> = b[at..b.len().min(at + 200)]
            .iter()
            .copied()
            .filter(|c| !c.is_ascii_whitespace())
            .collect();
        let Some(arg) = rest.strip_prefix(b"(LENGTH_MEASURE(".as_slice()) else {
            continue;
        };
        let num: String = arg
            .iter()
            .take_while(|c| c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'E' | b'+' | b'-'))
            .map(|&c| c as char)
            .collect();
        if let Ok(x) = num.parse::<f64>() {
            if x.is_finite() && x > 0.0 {
                found = Some(found.map_or(x, |f| f.max(x)));
            }
        }
    }
    found
}

/// The first entity reference (`#n`) in `text`.
fn first_ref(text: &str) -> Option<u64> {
    let digits: String = text[text.find('#')? + 1..]
        .chars()
        .take_while(|d| d.is_ascii_digit())
        .collect();
    digits.parse().ok()
}

/// Millimetres in an SI length unit of this prefix.
fn si_mm(prefix: &str) -> f64 {
    match prefix {
        ".MILLI." => 1.0,
        ".CENTI." => 10.0,
        ".DECI." => 100.0,
        ".KILO." => 1.0e6,
        ".MICRO." => 1.0e-3,
        _ => 1000.0, // `$`: plain metres
    }
}

/// Millimetres per length unit: the LENGTH_UNIT the first GLOBAL_UNIT_ASSIGNED_CONTEXT names
/// (truck does not apply units). A conversion-based unit (an inch) is defined by an SI one, so
/// the unit the context assigns decides, not the first LENGTH_UNIT in the file; 1 when the
/// file names no LENGTH_UNIT (`has_length_unit`).
pub fn length_unit_mm(has_length_unit: bool, text: &str) -> f64 {
    if !has_length_unit {
        return 1.0;
    }
    let upper = text.to_ascii_uppercase();
    let chunks: Vec<&str> = upper.split(';').collect();
    let id_of = |c: &str| -> Option<u64> {
        let c = c.trim_start();
        let rest = c.strip_prefix('#')?;
        let digits: String = rest.chars().take_while(|d| d.is_ascii_digit()).collect();
        digits.parse().ok()
    };
    let units: HashMap<u64, &str> = chunks
        .iter()
        .filter(|c| c.contains("LENGTH_UNIT"))
        .filter_map(|c| Some((id_of(c)?, *c)))
        .collect();
    let assigned = chunks.iter().find_map(|c| {
        let at = c.find("GLOBAL_UNIT_ASSIGNED_CONTEXT(")?;
        let list = &c[at..];
        let list = &list[..list.find(')').unwrap_or(list.len())];
        list.split(['#', ',', '(', ')', ' '])
            .filter_map(|t| t.trim().parse::<u64>().ok())
            .find_map(|id| units.get(&id).copied())
    });
    let measures: HashMap<u64, &str> = chunks
        .iter()
        .filter(|c| c.contains("LENGTH_MEASURE_WITH_UNIT"))
        .filter_map(|c| Some((id_of(c)?, *c)))
        .collect();
    // a conversion-based unit is its LENGTH_MEASURE_WITH_UNIT's value in its own unit (one
    // step down: an SI unit), whatever its name
    let converted = |chunk: &str| -> Option<f64> {
        let at = chunk.find("CONVERSION_BASED_UNIT(")?;
        let rest = &chunk[at..];
        let m = first_ref(rest)?;
        let measure = measures.get(&m)?;
        let inner = &measure[measure.find("LENGTH_MEASURE(")? + 15..];
        let x: f64 = inner[..inner.find(')')?].trim().parse().ok()?;
        let unit = first_ref(inner)?;
        let base = units.get(&unit)?;
        let pos = base.find("SI_UNIT(")?;
        let prefix = base[pos + 8..].split(',').next().unwrap_or("").trim();
        Some(x * si_mm(prefix))
    };
    let value = |chunk: &str| -> Option<f64> {
        if chunk.contains("CONVERSION_BASED_UNIT") {
            if chunk.contains("'INCH'") {
                return Some(25.4);
            }
            if chunk.contains("'FOOT'") {
                return Some(304.8);
            }
            return converted(chunk).filter(|f| f.is_finite() && *f > 0.0);
        }
        let pos = chunk.find("SI_UNIT(")?;
        Some(si_mm(
            chunk[pos + 8..].split(',').next().unwrap_or("").trim(),
        ))
    };
    if let Some(v) = assigned.and_then(value) {
        return v;
    }
    chunks
        .iter()
        .filter(|c| c.contains("LENGTH_UNIT"))
        .find_map(|c| value(c))
        .unwrap_or(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stated_tolerance_is_the_largest_length_uncertainty() {
        let t = "#1=(LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.));\n\
                 #2=UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-3),#1,'é','ü');\n\
                 #3=UNCERTAINTY_MEASURE_WITH_UNIT( LENGTH_MEASURE ( 2.5E-2 ),#1,'','');\n\
                 #4=UNCERTAINTY_MEASURE_WITH_UNIT(PLANE_ANGLE_MEASURE(0.5),#1,'','ä');";
        assert_eq!(uncertainty(t), Some(2.5e-2));
        // a multi-byte character right after the keyword cannot split a slice
        assert_eq!(uncertainty("UNCERTAINTY_MEASURE_WITH_UNIT€"), None);
        assert_eq!(uncertainty("no such entity"), None);
    }
}
