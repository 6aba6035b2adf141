//! An SVG picture of a mesh: quads filled by distortion D on the viridis scale (triangles of
//! filled faces by their smallest angle, on their own scale), welds marked; and the legend of
//! those colours on their own (`docs/colour_legend.svg`).

use crate::mesh::colour::{colour, VIRIDIS};
use crate::mesh::quality::QuadQuality;
use crate::mesh::QuadMesh;
use glam::{DVec2, DVec3};
use std::fmt::Write as _;
use std::io::Write;

/// One panel of the picture.
pub struct Panel<'a> {
    pub title: String,
    pub mesh: &'a QuadMesh,
    pub quality: &'a [QuadQuality],
}

/// Mean outward normal of a mesh (area weighted).
pub fn mean_normal(mesh: &QuadMesh) -> DVec3 {
    let n: DVec3 = (0..mesh.quads.len())
        .map(|k| {
            let [a, b, c, d] = mesh.quad_points(k);
            (c - a).cross(d - b)
        })
        .sum();
    if n.length() > 1e-12 {
        n.normalize()
    } else {
        DVec3::Z
    }
}

/// Where things go on the page: the view, the common scale, the panel and legend boxes.
struct Layout {
    /// View direction and the screen axes.
    n: DVec3,
    e1: DVec3,
    e2: DVec3,
    lo: DVec2,
    ext: DVec2,
    scale: f64,
    pw: f64,
    margin: f64,
    title_h: f64,
    legend_w: f64,
    width: f64,
    height: f64,
    /// Legend bar height.
    lh: f64,
}

impl Layout {
    fn new(panels: &[Panel], view: Option<DVec3>) -> Layout {
        let n = view
            .filter(|v| v.length() > 0.0)
            .map(|v| v.normalize())
            .or_else(|| panels.first().map(|p| mean_normal(p.mesh)))
            .unwrap_or(DVec3::Z);
        // screen axes: world X (or Y) projected into the view plane, and the normal × it
        let pick = if n.cross(DVec3::X).length() > 0.3 {
            DVec3::X
        } else {
            DVec3::Y
        };
        let e1 = (pick - n * pick.dot(n)).normalize();
        let e2 = n.cross(e1);
        let to2 = |p: DVec3| DVec2::new(p.dot(e1), p.dot(e2));
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for x in panels.iter().flat_map(|p| &p.mesh.nodes) {
            lo = lo.min(to2(*x));
            hi = hi.max(to2(*x));
        }
        if !lo.is_finite() {
            lo = DVec2::ZERO;
            hi = DVec2::ONE;
        }
        let ext = (hi - lo).max(DVec2::splat(1e-12));
        let pw = 460.0;
        let scale = pw / ext.x.max(ext.y * 0.75);
        let ph = (ext.y * scale).max(60.0);
        let (margin, title_h, legend_w) = (20.0, 34.0, 90.0);
        let lh = ph.clamp(120.0, 260.0);
        Layout {
            n,
            e1,
            e2,
            lo,
            ext,
            scale,
            pw,
            margin,
            title_h,
            legend_w,
            width: margin + panels.len() as f64 * (pw + margin) + legend_w,
            height: (title_h + ph + 2.0 * margin).max(title_h + margin + lh + 60.0),
            lh,
        }
    }

    /// Page position of `q` in panel `k`.
    fn xy(&self, k: usize, q: DVec3) -> (f64, f64) {
        let ox = self.margin + k as f64 * (self.pw + self.margin);
        let oy = self.title_h + self.margin;
        let v = DVec2::new(q.dot(self.e1), q.dot(self.e2)) - self.lo;
        (ox + v.x * self.scale, oy + (self.ext.y - v.y) * self.scale)
    }
}

/// Write the panels side by side, each seen orthographically along `-view` (default: the first
/// panel's mean normal), at one common scale.
pub fn write(panels: &[Panel], view: Option<DVec3>, out: &mut dyn Write) -> std::io::Result<()> {
    let l = Layout::new(panels, view);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#,
        w = l.width,
        h = l.height
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (k, p) in panels.iter().enumerate() {
        panel(&mut s, &l, k, p);
    }
    legend(&mut s, &l);
    let _ = writeln!(s, "</svg>");
    out.write_all(s.as_bytes())
}

/// The colour legend of the SVG and glTF pictures on its own: the D scale of quads, the
/// smallest-angle scale of fill triangles, inverted elements, welds and grid lines.
pub fn legend_picture() -> String {
    let (w, x0, bar) = (460.0, 190.0, 240.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="210" viewBox="0 0 {w:.0} 210" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<defs><linearGradient id="viridis" x1="0" y1="0" x2="1" y2="0">"#
    );
    for (t, _) in VIRIDIS {
        let _ = writeln!(s, r#"<stop offset="{t}" stop-color="{}"/>"#, colour(t));
    }
    let _ = writeln!(s, "</linearGradient></defs>");
    let (lo, hi) = crate::mesh::colour::TRIANGLE_ANGLES;
    let scales = [
        (
            "quads: distortion D",
            [0.0, 0.25, 0.5, 0.75, 1.0].map(|t| (t, format!("{t:.2}"))),
        ),
        (
            "fill triangles: smallest angle",
            [0.0, 0.25, 0.5, 0.75, 1.0].map(|t| (t, format!("{:.0}°", lo + t * (hi - lo)))),
        ),
    ];
    for (k, (name, ticks)) in scales.iter().enumerate() {
        let y = 24.0 + 52.0 * k as f64;
        let _ = writeln!(s, r#"<text x="12" y="{:.1}">{name}</text>"#, y + 13.0);
        let _ = writeln!(
            s,
            r##"<rect x="{x0}" y="{y}" width="{bar}" height="16" fill="url(#viridis)" stroke="#1a1a1a" stroke-width="0.5"/>"##
        );
        for (t, label) in ticks {
            let x = x0 + bar * t;
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#1a1a1a"/><text x="{x:.1}" y="{:.1}" text-anchor="middle" font-size="11">{label}</text>"##,
                y + 16.0,
                y + 20.0,
                y + 32.0
            );
        }
    }
    let y = 132.0;
    let _ = writeln!(
        s,
        r##"<rect x="12" y="{y}" width="16" height="12" fill="#d62728"/><text x="34" y="{:.1}">inverted (either kind)</text>"##,
        y + 10.0
    );
    let _ = writeln!(
        s,
        r##"<circle cx="{:.1}" cy="{:.1}" r="5" fill="#ff2a6d"/><text x="{:.1}" y="{:.1}">weld node</text>"##,
        x0 + 8.0,
        y + 6.0,
        x0 + 20.0,
        y + 10.0
    );
    let _ = writeln!(
        s,
        r##"<line x1="12" y1="{:.1}" x2="28" y2="{:.1}" stroke="#141414" stroke-width="1.5"/><text x="34" y="{:.1}">grid line (element edge)</text>"##,
        y + 34.0,
        y + 34.0,
        y + 38.0
    );
    let _ = writeln!(
        s,
        r#"<text x="12" y="{:.1}" font-size="11">yellow is ideal: a square quad (D = 1), an equilateral triangle (60°)</text>"#,
        y + 64.0
    );
    let _ = writeln!(s, "</svg>");
    s
}

/// Panel `k`: its title, its elements farthest first, its welds.
fn panel(s: &mut String, l: &Layout, k: usize, p: &Panel) {
    let ox = l.margin + k as f64 * (l.pw + l.margin);
    let min_d = p
        .quality
        .iter()
        .map(|q| q.distortion)
        .fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-size="15">{} — min D {:.3}</text>"#,
        ox,
        l.margin + 8.0,
        xml_escape(&p.title),
        if min_d.is_finite() { min_d } else { 0.0 }
    );
    let _ = writeln!(
        s,
        r##"<g class="mesh" stroke="#1a1a1a" stroke-width="0.35">"##
    );
    // painter's order: farthest first; quads are elements 0.., triangles follow
    let nq = p.mesh.quads.len();
    let corners = |e: usize| -> Vec<DVec3> {
        if e < nq {
            p.mesh.quad_points(e).to_vec()
        } else {
            p.mesh.tris[e - nq]
                .iter()
                .map(|&i| p.mesh.nodes[i])
                .collect()
        }
    };
    let keys: Vec<f64> = (0..nq + p.mesh.tris.len())
        .map(|e| {
            let c = corners(e);
            c.iter().map(|x| x.dot(l.n)).sum::<f64>() / c.len() as f64
        })
        .collect();
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
    for e in order {
        let c = corners(e);
        let pts: Vec<String> = c
            .iter()
            .map(|&x| {
                let (a, b) = l.xy(k, x);
                format!("{a:.2},{b:.2}")
            })
            .collect();
        let pts = pts.join(" ");
        if e < nq {
            let d = p.quality.get(e).map(|q| q.distortion).unwrap_or(0.0);
            let _ = writeln!(
                s,
                r#"<polygon class="quad" points="{pts}" fill="{}"><title>element {e} D {d:.3}</title></polygon>"#,
                colour(d),
            );
        } else {
            let t = &p.mesh.tris[e - nq];
            let up = t.iter().map(|&i| p.mesh.normals[i]).sum::<DVec3>();
            let q = crate::mesh::quality::tri_quality(&[c[0], c[1], c[2]], Some(up));
            let _ = writeln!(
                s,
                r#"<polygon class="tri" points="{pts}" fill="{}"><title>triangle {e} smallest angle {:.1}°</title></polygon>"#,
                colour(crate::mesh::colour::triangle_value(&q)),
                q.min_angle_deg,
            );
        }
    }
    let _ = writeln!(s, "</g>");
    for w in &p.mesh.welds {
        let (a, b) = l.xy(k, w.position);
        let (na, nb) = l.xy(k, p.mesh.nodes[w.node]);
        let _ = writeln!(
            s,
            r##"<circle class="weld-node" cx="{na:.2}" cy="{nb:.2}" r="4.5" fill="none" stroke="#ff2a6d" stroke-width="1.2"/>"##
        );
        let _ = writeln!(
            s,
            r##"<circle class="weld" cx="{a:.2}" cy="{b:.2}" r="2.2" fill="#ff2a6d"><title>weld {}</title></circle>"##,
            xml_escape(&w.id)
        );
    }
}

/// The colour bar of D, the inverted swatch and the weld mark.
fn legend(s: &mut String, l: &Layout) {
    let lx = l.width - l.legend_w + 10.0;
    let ly = l.title_h + l.margin;
    let lh = l.lh;
    let _ = writeln!(
        s,
        r#"<defs><linearGradient id="viridis" x1="0" y1="1" x2="0" y2="0">"#
    );
    for (t, _) in VIRIDIS {
        let _ = writeln!(s, r#"<stop offset="{t}" stop-color="{}"/>"#, colour(t));
    }
    let _ = writeln!(s, "</linearGradient></defs>");
    let _ = writeln!(
        s,
        r#"<text x="{lx:.1}" y="{:.1}" font-size="12">D</text>"#,
        ly - 6.0
    );
    let _ = writeln!(
        s,
        r##"<rect x="{lx:.1}" y="{ly:.1}" width="16" height="{lh:.1}" fill="url(#viridis)" stroke="#1a1a1a" stroke-width="0.5"/>"##
    );
    for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
        let y = ly + lh * (1.0 - t);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="11">{t:.2}</text>"#,
            lx + 20.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        s,
        r##"<rect x="{lx:.1}" y="{:.1}" width="16" height="10" fill="#d62728"/><text x="{:.1}" y="{:.1}" font-size="11">&lt; 0</text>"##,
        ly + lh + 12.0,
        lx + 20.0,
        ly + lh + 21.0
    );
    let _ = writeln!(
        s,
        r##"<circle cx="{:.1}" cy="{:.1}" r="2.2" fill="#ff2a6d"/><text x="{:.1}" y="{:.1}" font-size="11">weld</text>"##,
        lx + 8.0,
        ly + lh + 40.0,
        lx + 20.0,
        ly + lh + 44.0
    );
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_scale_ends() {
        assert_eq!(colour(0.0), "#440154");
        assert_eq!(colour(1.0), "#fde725");
        assert_eq!(colour(2.0), "#fde725");
        assert_eq!(colour(-0.1), "#d62728");
        assert_eq!(colour(f64::NAN), "#d62728");
    }
}
