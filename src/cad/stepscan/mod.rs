//! A STEP file read by a small bounded parser (docs/ARCHITECTURE.md, "STEP import"), in
//! place of ruststep's, which overflows its stack on deep lists, panics on integers beyond 64
//! bits and refuses the whole file for one bad entity. Every entity instance of the DATA
//! section is read into ruststep's AST (as its parser would give it); an entity that is
//! malformed is left out with a warning naming its `#id`, line and column (as OpenCASCADE
//! reads past it), and what cannot be read past is refused with its line and column.
//! B-spline entities are checked for sane degrees and knot counts. Line and column numbers
//! are 1-based.

mod check;
mod parser;

use check::{check_bspline, check_enumerations};
pub(crate) use parser::id_of;
use parser::{skip_blank, skip_string, Parser};
use ruststep::ast::EntityInstance;
use std::borrow::Cow;

/// Lists nested deeper than this are refused (OpenCASCADE files nest 3 deep).
pub const MAX_DEPTH: usize = 64;
/// The largest B-spline degree accepted (OpenCASCADE's own limit is 25).
pub const MAX_DEGREE: i64 = 25;

/// A file that cannot be read: where, and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanError {
    pub line: usize,
    pub column: usize,
    pub what: String,
}

impl std::fmt::Display for ScanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {}, column {}: {}",
            self.line, self.column, self.what
        )
    }
}

/// The text to hand to the STEP parser (blanked where entities were left out, so lines keep
/// their numbers), and what was left out or mended.
#[derive(Debug)]
pub struct Prepared<'a> {
    pub text: Cow<'a, str>,
    pub warnings: Vec<String>,
    /// The DATA section's entity instances that were kept, in file order, as the STEP parser
    /// (ruststep) would give them.
    pub entities: Vec<EntityInstance>,
}

/// Line and column of byte `at`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..at.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |k| k + 1);
    (
        line,
        String::from_utf8_lossy(&before[start..]).chars().count() + 1,
    )
}

fn err_at(text: &str, at: usize, what: String) -> ScanError {
    let (line, column) = line_col(text, at);
    ScanError { line, column, what }
}

/// Check and mend a STEP file's text: a BOM and comments before `ISO-10303-21;` are passed
/// over, a missing `ENDSEC;` or `END-ISO-10303-21;` at the end is supplied, malformed entities
/// are left out, NUL bytes read as blanks, an entity defined twice read as first defined;
/// out-of-range entity ids and a file with no DATA section are refused.
pub fn prepare(text: &str) -> Result<Prepared<'_>, ScanError> {
    if let Some(at) = text.find('\0') {
        // a stray NUL (a bad copy, a padded record) is read as a blank, as OpenCASCADE does;
        // a binary file is refused below: it does not start as a STEP file
        let (line, _) = line_col(text, at);
        let count = text.bytes().filter(|&b| b == 0).count();
        let clean = text.replace('\0', " ");
        let mut p = prepare_text(&clean)?;
        p.warnings.insert(
            0,
            format!("line {line}: {count} NUL byte(s) in the text, read as blanks"),
        );
        return Ok(Prepared {
            text: Cow::Owned(p.text.into_owned()),
            warnings: p.warnings,
            entities: p.entities,
        });
    }
    prepare_text(text)
}

/// [`prepare`] of text with no NUL byte.
fn prepare_text(text: &str) -> Result<Prepared<'_>, ScanError> {
    let mut warnings = vec![];
    let body = text.strip_prefix('\u{feff}').unwrap_or(text);
    let start = skip_blank(body.as_bytes(), 0);
    if !body[start..].starts_with("ISO-10303-21") {
        return Err(err_at(
            text,
            start + text.len() - body.len(),
            "not a STEP file (expected ISO-10303-21; at its start)".into(),
        ));
    }
    // the shapes need nothing from the HEADER: a malformed one is named and read past, as
    // OpenCASCADE does
    if let Err(e) = check_header(body, start) {
        warnings.push(format!(
            "{e} (the HEADER is not needed for the shapes: read on)"
        ));
    }
    let Some(data) = find_keyword(body, "DATA;", start) else {
        return Err(err_at(
            text,
            text.len(),
            "the file has no DATA section".into(),
        ));
    };
    let mut blanks: Vec<(usize, usize)> = vec![];
    let mut entities = vec![];
    let (end, closed) = scan_data(
        body,
        data + "DATA;".len(),
        (&mut blanks, &mut warnings),
        &mut entities,
    )?;
    let mut tail: &[u8] = b"";
    if !closed {
        let (line, _) = line_col(body, end);
        warnings.push(format!(
            "line {line}: the DATA section has no ENDSEC (a truncated file?): read as far as it goes"
        ));
        tail = b"\nENDSEC;\nEND-ISO-10303-21;\n";
    } else if find_keyword(body, "END-ISO-10303-21;", end).is_none() {
        warnings.push("the file has no END-ISO-10303-21; at its end".into());
        tail = b"\nEND-ISO-10303-21;\n";
    }
    let unchanged = warnings.is_empty() && start == 0 && body.len() == text.len();
    let text = if unchanged {
        Cow::Borrowed(text)
    } else {
        // only a mended file is copied: what came before ISO-10303-21 (a BOM, comments) is
        // dropped, as the parser wants none; left-out entities become blanks, keeping lines
        let keep = if closed { body.len() } else { end };
        let mut out = body.as_bytes()[..keep].to_vec();
        for &(a, b) in &blanks {
            for c in &mut out[a..b.min(keep)] {
                if *c != b'\n' && *c != b'\r' {
                    *c = b' ';
                }
            }
        }
        out.extend_from_slice(tail);
        let out = out.split_off(start);
        Cow::Owned(
            String::from_utf8(out)
                .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()),
        )
    };
    Ok(Prepared {
        text,
        warnings,
        entities,
    })
}

/// The HEADER section's records are well formed (a warning if not: the shapes do not need them).
fn check_header(text: &str, start: usize) -> Result<(), ScanError> {
    let b = text.as_bytes();
    let mut p = Parser {
        b,
        at: start + "ISO-10303-21".len(),
        depth: 0,
    };
    let fail = |p: &Parser, what: String| Err(err_at(text, p.at, what));
    if p.expect(b';').is_err() {
        return fail(&p, "expected ';' after ISO-10303-21".into());
    }
    p.peek();
    if !starts_keyword(&b[p.at..], b"HEADER;") {
        return fail(&p, "expected HEADER;".into());
    }
    p.at += "HEADER;".len();
    loop {
        p.peek();
        if starts_keyword(&b[p.at..], b"ENDSEC;") {
            return Ok(());
        }
        if p.at >= b.len() {
            return fail(&p, "the HEADER section has no ENDSEC;".into());
        }
        if let Err(e) = p.record().and_then(|_| p.expect(b';')) {
            return Err(err_at(text, e.at, format!("in the HEADER: {}", e.what)));
        }
    }
}

/// `b` starts with the section keyword `keyword`, in any case (OpenCASCADE reads `EndSec;`).
fn starts_keyword(b: &[u8], keyword: &[u8]) -> bool {
    b.len() >= keyword.len() && b[..keyword.len()].eq_ignore_ascii_case(keyword)
}

/// The first `keyword` from `from` on (in any case) that is not inside a string or comment.
fn find_keyword(text: &str, keyword: &str, from: usize) -> Option<usize> {
    let b = text.as_bytes();
    let mut at = from;
    while at < b.len() {
        match b[at] {
            b'\'' => at = skip_string(b, at).unwrap_or(b.len()),
            b'/' if b.get(at + 1) == Some(&b'*') => at = skip_blank(b, at),
            _ if starts_keyword(&b[at..], keyword.as_bytes()) => return Some(at),
            _ => at += 1,
        }
    }
    None
}

/// Read every entity instance from `at` to `ENDSEC;`, noting in `blanks` the spans of those
/// left out. Returns where the section ends and whether it was closed. A big section is read
/// in pieces in parallel, cut where a line starts an instance; should a piece not end where it
/// was cut (an instance across the cut, an error that cannot be read past), the section is
/// read again from the start in one piece, for the true result.
fn scan_data(
    text: &str,
    at: usize,
    (blanks, warnings): (&mut Vec<(usize, usize)>, &mut Vec<String>),
    entities: &mut Vec<EntityInstance>,
) -> Result<(usize, bool), ScanError> {
    let cuts = cut_points(text.as_bytes(), at, 4 * rayon::current_num_threads());
    scan_pieces(text, &cuts, (blanks, warnings), entities)
}

/// [`scan_data`] over the pieces between `cuts` (the section's start first, the end last).
fn scan_pieces(
    text: &str,
    cuts: &[usize],
    (blanks, warnings): (&mut Vec<(usize, usize)>, &mut Vec<String>),
    entities: &mut Vec<EntityInstance>,
) -> Result<(usize, bool), ScanError> {
    use rayon::prelude::*;
    let (b, at) = (text.as_bytes(), cuts[0]);
    let pieces: Vec<Piece> = cuts
        .par_windows(2)
        .map(|w| scan_piece(text, w[0], w[1]))
        .collect();
    let mut ids: Vec<(u64, usize)> = vec![];
    let mut end = None;
    for (k, piece) in pieces.into_iter().enumerate() {
        let whole = k + 2 == cuts.len();
        match piece.end {
            // this piece ends the section (or the file): the pieces after it are not read
            Ok(e) if e.1 || whole => end = Some(Ok(e)),
            Ok(e) if e.0 == cuts[k + 1] => {}
            _ if cuts.len() > 2 => {
                blanks.clear();
                warnings.clear();
                entities.clear();
                let one = scan_piece(text, at, b.len());
                blanks.extend(one.blanks);
                warnings.extend(one.warnings);
                entities.extend(one.entities);
                let mut ids = one.ids;
                return finish_data(text, &mut ids, one.end, (warnings, entities));
            }
            _ => end = Some(piece.end),
        }
        blanks.extend(piece.blanks);
        warnings.extend(piece.warnings);
        entities.extend(piece.entities);
        ids.extend(piece.ids);
        if end.is_some() {
            break;
        }
    }
    finish_data(
        text,
        &mut ids,
        end.unwrap_or(Ok((b.len(), false))),
        (warnings, entities),
    )
}

/// Where to cut `b[at..]` into about `pieces` pieces: the starts of lines that start an
/// instance (`#` and a digit), `at` first and the end last. Small sections stay whole.
fn cut_points(b: &[u8], at: usize, pieces: usize) -> Vec<usize> {
    let mut cuts = vec![at];
    let len = b.len() - at.min(b.len());
    if len >= 1 << 20 && pieces > 1 {
        for k in 1..pieces {
            let from = (at + len * k / pieces).max(*cuts.last().unwrap_or(&at));
            let next = b[from..]
                .windows(3)
                .position(|w| w[0] == b'\n' && w[1] == b'#' && w[2].is_ascii_digit())
                .map(|i| from + i + 1);
            match next {
                Some(i) if i > *cuts.last().unwrap_or(&at) => cuts.push(i),
                _ => break,
            }
        }
    }
    cuts.push(b.len());
    cuts
}

/// What one piece of the DATA section holds.
struct Piece {
    entities: Vec<EntityInstance>,
    /// (id, start) of every instance read (left out or not).
    ids: Vec<(u64, usize)>,
    blanks: Vec<(usize, usize)>,
    warnings: Vec<String>,
    /// Where reading stopped (the section's end, the piece's end, the file's end) and whether
    /// at `ENDSEC;`; or what cannot be read past.
    end: Result<(usize, bool), ScanError>,
}

/// Read the instances from `at` until `until` (or `ENDSEC;`); an instance that runs past
/// `until` stops it there, so the piece does not end where it was cut.
fn scan_piece(text: &str, mut at: usize, until: usize) -> Piece {
    let b = text.as_bytes();
    let mut piece = Piece {
        ids: Vec::with_capacity(count_lines_starting(&b[at..until], b'#')),
        entities: vec![],
        blanks: vec![],
        warnings: vec![],
        end: Ok((until, false)),
    };
    piece.entities.reserve(piece.ids.capacity());
    loop {
        at = skip_blank(b, at);
        if at >= until {
            piece.end = Ok((at.max(until).min(b.len()), false));
            return piece;
        }
        if starts_keyword(&b[at..], b"ENDSEC;") {
            piece.end = Ok((at + "ENDSEC;".len(), true));
            return piece;
        }
        let start = at;
        let mut p = Parser { b, at, depth: 0 };
        let parsed = p.instance();
        // the end of this instance: its ';', or the next line starting an instance
        let end = match &parsed {
            Ok(_) => p.at,
            Err(_) => resync(b, p.at.max(start + 1)),
        };
        // an instance left out: its id and why
        let left_out = match parsed {
            Ok(inst) => {
                piece.ids.push((id_of(&inst), start));
                match check_bspline(&inst).or_else(|| check_enumerations(&inst)) {
                    Some(why) => Some((format!("#{}", id_of(&inst)), why)),
                    None => {
                        piece.entities.push(inst);
                        None
                    }
                }
            }
            Err(e) if e.fatal => {
                piece.end = Err(err_at(text, e.at, e.what));
                return piece;
            }
            Err(e) => {
                let (line, column) = line_col(text, e.at);
                let why = format!("{} at line {line}, column {column}", e.what);
                Some((entity_id_at(b, start), why))
            }
        };
        if let Some((id, why)) = left_out {
            let (blanks, warnings) = (&mut piece.blanks, &mut piece.warnings);
            leave_out(text, start, end, &id, &why, blanks, warnings);
        }
        at = end;
        if at > until {
            // across the cut
            piece.end = Ok((at, false));
            return piece;
        }
    }
}

/// Lines of `b` that start with `c` (a bound on the instances to come).
fn count_lines_starting(b: &[u8], c: u8) -> usize {
    b.windows(2).filter(|w| w[0] == b'\n' && w[1] == c).count() + 1
}

/// The end of the DATA section, unless an entity was defined twice before it (or before
/// the error that ended it): then the first second definition in the file, named with the
/// line of its first.
fn finish_data(
    text: &str,
    ids: &mut [(u64, usize)],
    end: Result<(usize, bool), ScanError>,
    (warnings, entities): (&mut Vec<String>, &mut Vec<EntityInstance>),
) -> Result<(usize, bool), ScanError> {
    ids.sort_unstable();
    let again: Vec<&[(u64, usize)]> = ids.windows(2).filter(|w| w[0].0 == w[1].0).collect();
    if again.is_empty() {
        return end;
    }
    // an id defined twice: the first definition is kept, as OpenCASCADE reads such files
    for w in again.iter().take(20) {
        let (first, _) = line_col(text, w[0].1);
        let (line, _) = line_col(text, w[1].1);
        warnings.push(format!(
            "line {line}: entity #{} is defined again (first at line {first}): the first is kept",
            w[0].0
        ));
    }
    if again.len() > 20 {
        warnings.push(format!("{} more entities defined again", again.len() - 20));
    }
    let mut seen = std::collections::HashSet::with_capacity(entities.len());
    entities.retain(|e| seen.insert(id_of(e)));
    end
}

/// `#123`, or what starts at `at` when it is no entity id.
fn entity_id_at(b: &[u8], at: usize) -> String {
    let n = b[at..]
        .iter()
        .skip(1)
        .take_while(|c| c.is_ascii_digit())
        .count();
    if b.get(at) == Some(&b'#') && n > 0 {
        String::from_utf8_lossy(&b[at..at + 1 + n.min(24)]).into_owned()
    } else {
        "an entity".into()
    }
}

/// Note `start..end` to be blanked, and say so.
fn leave_out(
    text: &str,
    start: usize,
    end: usize,
    id: &str,
    why: &str,
    blanks: &mut Vec<(usize, usize)>,
    warnings: &mut Vec<String>,
) {
    let (line, _) = line_col(text, start);
    warnings.push(format!("line {line}: entity {id} left out: {why}"));
    blanks.push((start, end));
}

/// After a malformed instance: the byte after the next `;` outside strings, or the start of
/// the next line that begins an instance, whichever comes first.
fn resync(b: &[u8], mut at: usize) -> usize {
    while at < b.len() {
        match b[at] {
            b';' => return at + 1,
            b'\'' => at = skip_string(b, at).unwrap_or(b.len()),
            b'\n' if b.get(at + 1) == Some(&b'#') || starts_keyword(&b[at + 1..], b"ENDSEC;") => {
                return at + 1
            }
            _ => at += 1,
        }
    }
    b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(data: &str) -> String {
        format!("ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('X'));\nENDSEC;\nDATA;\n{data}\nENDSEC;\nEND-ISO-10303-21;\n")
    }

    /// A big DATA section read in parallel pieces gives what reading it in one piece gives:
    /// its entities, warnings and blanks, or its error; also with an instance across a cut
    /// (a string holding a line that looks like an instance) and a duplicate far apart.
    #[test]
    fn a_section_read_in_pieces_is_the_section_read_whole() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let body = |extra: &dyn Fn(usize) -> String| -> String {
            (0..60_000)
                .map(|k| match k {
                    20_000 => "#20000=FOO(1,,2);\n".to_string(),
                    _ => format!(
                        "#{k}=CARTESIAN_POINT('p{k}',({k}.,0.5,-1.E-3));\n{}",
                        extra(k)
                    ),
                })
                .collect()
        };
        let plain = file(&body(&|_| String::new()));
        let across = file(&body(&|k| {
            if k % 7_000 == 0 {
                format!("#{}=NAME('a\n#{}=B(1);\n');\n", 100_000 + k, 200_000 + k)
            } else {
                String::new()
            }
        }));
        let twice = file(&body(&|k| {
            if k == 55_000 {
                "#3=A(1);\n".to_string()
            } else {
                String::new()
            }
        }));
        for t in [plain, across, twice] {
            assert!(t.len() > 1 << 21);
            let whole = {
                let at = t.find("DATA;").unwrap() + 5;
                let mut one = scan_piece(&t, at, t.len());
                let mut ids = one.ids.clone();
                let end = finish_data(
                    &t,
                    &mut ids,
                    one.end.clone(),
                    (&mut one.warnings, &mut one.entities),
                );
                (end, one)
            };
            let at = t.find("DATA;").unwrap() + 5;
            // the pieces the file would be cut into, and a cut inside a string
            let mut cuts = cut_points(t.as_bytes(), at, 8);
            assert!(cuts.len() > 3);
            if let Some(inner) = t.find("'a\n#") {
                cuts.insert(cuts.partition_point(|&c| c < inner), inner + 3);
            }
            for (k, cuts) in [cut_points(t.as_bytes(), at, 8), cuts].iter().enumerate() {
                let (mut blanks, mut warnings, mut entities) = (vec![], vec![], vec![]);
                let got = pool
                    .install(|| scan_pieces(&t, cuts, (&mut blanks, &mut warnings), &mut entities));
                assert_eq!(got, whole.0, "cuts {k}");
                if got.is_ok() {
                    assert_eq!(warnings, whole.1.warnings, "cuts {k}");
                    assert_eq!(blanks, whole.1.blanks, "cuts {k}");
                    assert_eq!(entities, whole.1.entities, "cuts {k}");
                }
            }
        }
    }

    #[test]
    fn a_malformed_entity_is_left_out_with_its_line_and_the_rest_kept() {
        let t = file("#1=CARTESIAN_POINT('',(0.,0.,0.));\n#2=FOO(1,,2);\n#3=BAR((1,$,2));");
        let p = prepare(&t).unwrap();
        assert_eq!(p.warnings.len(), 1, "{:?}", p.warnings);
        assert!(
            p.warnings[0].starts_with("line 7: entity #2 left out"),
            "{:?}",
            p.warnings
        );
        assert!(p.text.contains("#1=CARTESIAN_POINT") && p.text.contains("#3=BAR"));
        assert!(!p.text.contains("FOO"));
        assert_eq!(p.text.lines().count(), t.lines().count());
    }

    #[test]
    fn what_cannot_be_read_past_is_refused_with_line_and_column() {
        let e = prepare(&file("#1=A(1);\n#99999999999999999999=B(2);")).unwrap_err();
        assert_eq!((e.line, e.column), (7, 2), "{e}");
        assert!(e.what.contains("beyond 2^63"));
        assert!(prepare("ISO-10303-21;\nHEADER;\nENDSEC;\n").is_err());
        assert!(prepare("\0\0PK\x03")
            .unwrap_err()
            .what
            .contains("not a STEP file"));
    }

    #[test]
    fn an_entity_defined_twice_is_read_as_first_defined_and_nul_bytes_as_blanks() {
        let t = file("#1=A(1);\n#1=B(2);\n#2=C(\0#1);");
        let p = prepare(&t).unwrap();
        let names: Vec<_> = p
            .entities
            .iter()
            .map(|e| match e {
                EntityInstance::Simple { record, .. } => record.name.clone(),
                _ => unreachable!(),
            })
            .collect();
        assert_eq!(names, ["A", "C"]);
        assert!(p.warnings[0].contains("1 NUL byte(s)"), "{:?}", p.warnings);
        assert!(
            p.warnings[1].contains("line 7: entity #1 is defined again (first at line 6)"),
            "{:?}",
            p.warnings
        );
        assert!(!p.text.contains('\0'));
    }

    #[test]
    fn an_enumeration_where_truck_expects_an_entity_is_left_out() {
        // ruststep reads `.T.` for the LINE's vector by unreachable!()
        let t = file(
            "#1=LINE('',#2,.T.);\n#2=EDGE_CURVE('',#3,#4,#1,.T.);\n#5=OPEN_SHELL('',(#6,.F.));",
        );
        let p = prepare(&t).unwrap();
        assert_eq!(p.entities.len(), 1, "{:?}", p.warnings);
        assert!(p.warnings[0].contains("LINE takes no enumeration at argument 3"));
        assert!(p.warnings[1].contains("OPEN_SHELL takes no enumeration at argument 2"));
    }

    #[test]
    fn a_malformed_header_is_named_and_read_past() {
        let t = "ISO-10303-21;\nHEADER;\nFILE_NAME('a',,;\nENDSEC;\nDATA;\n#1=A(1);\nENDSEC;\nEND-ISO-10303-21;\n";
        let p = prepare(t).unwrap();
        assert_eq!(p.entities.len(), 1);
        assert!(
            p.warnings
                .iter()
                .any(|w| w.contains("line 3") && w.contains("in the HEADER")),
            "{:?}",
            p.warnings
        );
    }

    #[test]
    fn deep_lists_big_integers_and_infinite_reals_are_left_out() {
        let deep = format!("#1=A({}1{});", "(".repeat(10_000), ")".repeat(10_000));
        for data in [
            deep.as_str(),
            "#1=A(123456789012345678901234567890);",
            "#1=A(1.E400);",
        ] {
            let t = file(data);
            let p = prepare(&t).unwrap();
            assert_eq!(p.warnings.len(), 1, "{data:.40}: {:?}", p.warnings);
        }
    }

    #[test]
    fn a_bom_leading_comments_and_missing_ends_are_mended() {
        let t = file("#1=A(1);");
        let with_bom = format!("\u{feff}/* exported */\n{t}");
        let p = prepare(&with_bom).unwrap();
        assert!(p.text.trim_start().starts_with("ISO-10303-21"));
        let cut = &t[..t.find("ENDSEC;\nEND-ISO").unwrap()];
        let p = prepare(cut).unwrap();
        assert!(p.text.contains("ENDSEC;\nEND-ISO-10303-21;"));
        assert_eq!(p.warnings.len(), 1);
    }

    #[test]
    fn b_splines_must_agree_with_their_knots() {
        let ok = "#1=B_SPLINE_CURVE_WITH_KNOTS('',1,(#2,#3),.UNSPECIFIED.,.F.,.F.,(2,2),(0.,1.),.UNSPECIFIED.);";
        let t = file(ok);
        assert!(prepare(&t).unwrap().warnings.is_empty());
        let absurd = "#1=B_SPLINE_CURVE_WITH_KNOTS('',1000000,(#2,#3,#4),.UNSPECIFIED.,.F.,.F.,(2,2),(0.,1.),.UNSPECIFIED.);";
        let t = file(absurd);
        let p = prepare(&t).unwrap();
        assert!(p.warnings[0].contains("degree 1000000"), "{:?}", p.warnings);
        let claims = "#1=B_SPLINE_CURVE_WITH_KNOTS('',3,(#2,#3,#4),.UNSPECIFIED.,.F.,.F.,(1000000,4),(0.,1.),.UNSPECIFIED.);";
        let t = file(claims);
        assert!(prepare(&t).unwrap().warnings[0].contains("do not agree"));
    }
}
