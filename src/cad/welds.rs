//! Weld files (CSV of points, MCF or xMCF connection files) → welds.

use crate::error::{Error, Result};
use glam::DVec3;
use std::collections::HashMap;
use std::path::Path;

/// A point constraint: a spot weld, load point or fastener centre.
#[derive(Clone, Debug, PartialEq)]
pub struct Weld {
    pub id: String,
    pub point: DVec3,
    /// 1-based line in its file.
    pub line: usize,
    /// The weld's diameter when its file gives one (an MCF `<info> dia 5. </info>`, a CSV
    /// `diameter` column), model units.
    pub diameter: Option<f64>,
}

/// Read a weld file: CSV, or an XML connection file (MCF, xMCF), told apart by content; the
/// points as written (see [`WeldFile::welds_in`] for a file that declares its unit).
pub fn read(path: &Path) -> Result<Vec<Weld>> {
    read_file(path).map(|f| f.welds)
}

/// A weld file's welds, and the connections it holds that are not point welds (MCF 1-D and
/// 2-D connections: seams, adhesive lines and faces) by kind and type, with their counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WeldFile {
    pub welds: Vec<Weld>,
    pub not_used: Vec<(String, usize)>,
    /// Millimetres per length unit the file declares (an xMCF's `<units length>`); None for
    /// CSV and MCF, whose points are in the model's units.
    pub mm_per_unit: Option<f64>,
}

impl WeldFile {
    /// The welds in the length unit of a model with `model_mm_per_unit` millimetres per unit:
    /// points and diameters of a file that declares its unit are scaled to the model's.
    pub fn welds_in(&self, model_mm_per_unit: f64) -> Vec<Weld> {
        let k = self.mm_per_unit.map_or(1.0, |f| f / model_mm_per_unit);
        if k == 1.0 {
            return self.welds.clone();
        }
        let scale = |w: &Weld| Weld {
            point: w.point * k,
            diameter: w.diameter.map(|d| d * k),
            ..w.clone()
        };
        self.welds.iter().map(scale).collect()
    }
}

/// Read a weld file: an MCF or xMCF when its first character is `<` (`.mcf` or `.xml`), else
/// CSV.
pub fn read_file(path: &Path) -> Result<WeldFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.into(),
        source,
    })?;
    if text
        .trim_start_matches('\u{feff}')
        .trim_start()
        .starts_with('<')
    {
        parse_mcf(&text, path)
    } else {
        parse(&text, path).map(|welds| WeldFile {
            welds,
            ..Default::default()
        })
    }
}

/// Parse an XML connection file: an MCF (`<xml_connection_file>`) or an xMCF (`<xmcf>`, the
/// automotive format of ISO/PAS 8329). Every 0-D connection is a weld; 1-D and 2-D connections
/// are counted as not used. Errors name the file and line.
pub fn parse_mcf(text: &str, path: &Path) -> Result<WeldFile> {
    let err = |line: usize, what: String| Error::WeldFile {
        path: path.into(),
        line,
        what,
    };
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| err(e.pos().row as usize, format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    let line_of = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row as usize;
    let xmcf = match root.tag_name().name() {
        "xml_connection_file" => false,
        "xmcf" | "xMCF" => true,
        other => {
            return Err(err(
                line_of(root),
                format!(
                    "<{other}> is no connection file (expected <xml_connection_file> or <xmcf>)"
                ),
            ))
        }
    };
    let mut out = WeldFile::default();
    if xmcf {
        out.mm_per_unit = Some(xmcf_length_unit(root).map_err(|(n, what)| err(line_of(n), what))?);
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    for c in root.descendants().filter(|n| n.is_element()) {
        let kind = c.tag_name().name();
        if kind == "connection_1d" || kind == "connection_2d" {
            let ty = if xmcf {
                xmcf_type(c).map(|t| t.tag_name().name().to_string())
            } else {
                text_of(c, "type")
            };
            let key = format!("{kind} {}", ty.unwrap_or_default());
            match out.not_used.iter_mut().find(|(k, _)| *k == key) {
                Some(e) => e.1 += 1,
                None => out.not_used.push((key, 1)),
            }
            continue;
        }
        if kind != "connection_0d" {
            continue;
        }
        let line = line_of(c);
        let named = if xmcf {
            c.attribute("ident")
                .or(c.attribute("label"))
                .map(str::to_string)
        } else {
            text_of(c, "id")
        };
        let id = named
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| format!("W{}", out.welds.len() + 1));
        let loc =
            text_of(c, "loc").ok_or_else(|| err(line, format!("connection {id} has no <loc>")))?;
        let xyz: Vec<f64> = loc
            .split_whitespace()
            .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<_>>()
            .filter(|v: &Vec<f64>| v.len() == 3)
            .ok_or_else(|| {
                err(
                    line,
                    format!("connection {id}: <loc> '{loc}' is not three numbers"),
                )
            })?;
        let diameter = if xmcf {
            xmcf_diameter(c).map_err(|what| err(line, format!("connection {id}: {what}")))?
        } else {
            mcf_diameter(c)
        };
        if let Some(first) = seen.insert(id.clone(), line) {
            return Err(err(
                line,
                format!("duplicate weld id '{id}' (first on line {first})"),
            ));
        }
        out.welds.push(Weld {
            id,
            point: DVec3::new(xyz[0], xyz[1], xyz[2]),
            line,
            diameter,
        });
    }
    Ok(out)
}

/// The trimmed text of `n`'s first child element named `tag`.
fn text_of(n: roxmltree::Node, tag: &str) -> Option<String> {
    n.children()
        .find(|c| c.has_tag_name(tag))
        .map(|c| c.text().unwrap_or("").trim().to_string())
}

/// An MCF connection's diameter: its `<info> dia D </info>`.
fn mcf_diameter(c: roxmltree::Node) -> Option<f64> {
    c.children()
        .filter(|n| n.has_tag_name("info"))
        .filter_map(|n| {
            let mut w = n.text().unwrap_or("").split_whitespace();
            (w.next()? == "dia").then(|| w.next()?.parse::<f64>().ok())?
        })
        .find(|d| d.is_finite() && *d > 0.0)
}

/// Children of an xMCF connection that are not its type element.
const XMCF_NOT_TYPE: [&str; 8] = [
    "loc",
    "loc_list",
    "appdata",
    "femdata",
    "contact_list",
    "custom_attributes_list",
    "stacking",
    "face_list",
];

/// An xMCF connection's type element (`<spotweld>`, `<rivet>`, `<seamweld>`, ...).
fn xmcf_type<'a, 'i>(c: roxmltree::Node<'a, 'i>) -> Option<roxmltree::Node<'a, 'i>> {
    c.children()
        .find(|n| n.is_element() && !XMCF_NOT_TYPE.contains(&n.tag_name().name()))
}

/// An xMCF 0-D connection's diameter: the type element's `diameter` (spotweld, gumdrop,
/// threaded connection, heat stake), `shaft_diameter` (rivet) or `button_diameter` (clinch).
fn xmcf_diameter(c: roxmltree::Node) -> std::result::Result<Option<f64>, String> {
    let Some(t) = xmcf_type(c) else {
        return Ok(None);
    };
    let Some((name, v)) = ["diameter", "shaft_diameter", "button_diameter"]
        .iter()
        .find_map(|a| t.attribute(*a).map(|v| (*a, v.trim())))
    else {
        return Ok(None);
    };
    match v.parse::<f64>() {
        Ok(d) if d.is_finite() && d > 0.0 => Ok(Some(d)),
        _ => Err(format!(
            "<{} {name}=\"{v}\"> is no positive number",
            t.tag_name().name()
        )),
    }
}

/// Millimetres per length unit of an xMCF (`<units length="mm|m|in|ft">`, mm by default).
fn xmcf_length_unit<'a, 'i>(
    root: roxmltree::Node<'a, 'i>,
) -> std::result::Result<f64, (roxmltree::Node<'a, 'i>, String)> {
    let Some(u) = root.children().find(|n| n.has_tag_name("units")) else {
        return Ok(1.0);
    };
    match u.attribute("length").map(str::trim) {
        None | Some("mm") => Ok(1.0),
        Some("m") => Ok(1000.0),
        Some("in") => Ok(25.4),
        Some("ft") => Ok(304.8),
        Some(other) => Err((
            u,
            format!("<units length=\"{other}\"> is none of mm, m, in, ft"),
        )),
    }
}

/// The finite number in column `col` of `rec`: None when the field is missing or empty, Err
/// saying why when it is no finite number.
fn number(
    rec: &csv::StringRecord,
    col: usize,
    name: &str,
) -> std::result::Result<Option<f64>, String> {
    let Some(field) = rec.get(col).filter(|f| !f.is_empty()) else {
        return Ok(None);
    };
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        Ok(_) => Err(format!(
            "'{field}' in column '{name}' is not a finite number"
        )),
        Err(_) => Err(format!("'{field}' in column '{name}' is not a number")),
    }
}

/// Parse weld CSV text; `path` only names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<Vec<Weld>> {
    let err = |line: usize, what: String| Error::WeldFile {
        path: path.into(),
        line,
        what,
    };
    // comment lines become blank lines, so byte offsets still give true line numbers
    let cleaned: String = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with('#') {
                ""
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let text = cleaned.as_str();
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| err(1, format!("cannot read the header: {e}")))?
        .clone();
    // the header is the first line that is neither blank nor a comment
    let header_line = text
        .lines()
        .position(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|k| k + 1)
        .unwrap_or(1);
    if headers.is_empty() || headers.iter().all(|h| h.is_empty()) {
        return Err(err(
            header_line.max(1),
            "no header line (expected id,x,y,z)".into(),
        ));
    }
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h.trim_start_matches('\u{feff}').eq_ignore_ascii_case(name))
    };
    let mut xyz = [0usize; 3];
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        xyz[k] = col(name).ok_or_else(|| {
            err(
                header_line.max(1),
                format!(
                    "missing column '{name}' in the header (found: {})",
                    headers.iter().collect::<Vec<_>>().join(",")
                ),
            )
        })?;
    }
    let id_col = col("id");
    let dia_col = col("diameter").or_else(|| col("dia"));
    // csv's line counter skips comment lines; the byte offset does not
    let line_of = |pos: Option<&csv::Position>| {
        pos.map(|p| {
            // a record's position can be taken before the blank lines that precede it
            let bytes = text.as_bytes();
            let mut b = (p.byte() as usize).min(bytes.len());
            while b < bytes.len() && (bytes[b] == b'\n' || bytes[b] == b'\r') {
                b += 1;
            }
            bytes[..b].iter().filter(|&&c| c == b'\n').count() + 1
        })
        .unwrap_or(0)
    };
    let mut welds = Vec::new();
    let mut seen: HashMap<String, usize> = HashMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = line_of(e.position());
            err(line, format!("malformed CSV: {e}"))
        })?;
        let line = line_of(rec.position());
        if rec.iter().all(|f| f.is_empty()) {
            continue;
        }
        let mut p = [0.0; 3];
        for k in 0..3 {
            p[k] = number(&rec, xyz[k], ["x", "y", "z"][k])
                .map_err(|what| err(line, what))?
                .ok_or_else(|| err(line, format!("no value in column '{}'", ["x", "y", "z"][k])))?;
        }
        let id = match id_col.and_then(|c| rec.get(c)).filter(|s| !s.is_empty()) {
            Some(s) => s.to_string(),
            None => format!("W{}", welds.len() + 1),
        };
        if let Some(first) = seen.get(&id) {
            return Err(err(
                line,
                format!("duplicate weld id '{id}' (first on line {first})"),
            ));
        }
        seen.insert(id.clone(), line);
        let diameter = match dia_col {
            Some(c) => number(&rec, c, "diameter")
                .map_err(|what| err(line, what))?
                .map(|d| {
                    (d > 0.0).then_some(d).ok_or_else(|| {
                        err(line, format!("'{d}' in column 'diameter' is not positive"))
                    })
                })
                .transpose()?,
            None => None,
        };
        welds.push(Weld {
            id,
            point: DVec3::from_array(p),
            line,
            diameter,
        });
    }
    Ok(welds)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(t: &str) -> Result<Vec<Weld>> {
        parse(t, Path::new("w.csv"))
    }

    #[test]
    fn reads_ids_comments_and_extra_columns() {
        let w = p("# spot welds\nid,x,y,z,dia\nA,1,2,3,6\n# skip\nB,4,5,6,6\n").unwrap();
        assert_eq!(w.len(), 2);
        assert_eq!(w[1].id, "B");
        assert_eq!(w[1].point, DVec3::new(4.0, 5.0, 6.0));
        assert_eq!(w[1].line, 5);
    }

    #[test]
    fn default_ids_in_file_order() {
        let w = p("z,y,x\n3,2,1\n6,5,4\n").unwrap();
        assert_eq!(w[0].id, "W1");
        assert_eq!(w[0].point, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(w[1].id, "W2");
    }

    #[test]
    fn bad_input_names_the_line() {
        let e = p("id,x,y\nA,1,2\n").unwrap_err().to_string();
        assert!(
            e.contains("w.csv:1") && e.contains("missing column 'z'"),
            "{e}"
        );
        let e = p("id,x,y,z\nA,1,2,3\nB,1,oops,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("w.csv:3") && e.contains("not a number"), "{e}");
        let e = p("id,x,y,z\nA,1,NaN,3\n").unwrap_err().to_string();
        assert!(e.contains("w.csv:2") && e.contains("finite"), "{e}");
        let e = p("id,x,y,z\nA,1,inf,3\n").unwrap_err().to_string();
        assert!(e.contains("finite"), "{e}");
        let e = p("id,x,y,z\nA,1,2,3\nA,4,5,6\n").unwrap_err().to_string();
        assert!(
            e.contains("w.csv:3") && e.contains("duplicate weld id 'A'"),
            "{e}"
        );
    }
}
