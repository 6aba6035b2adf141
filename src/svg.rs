//! An SVG picture of a mesh: quads filled by distortion D on the viridis scale (triangles of
//! filled faces by their scaled Jacobian), welds marked.

use crate::mesh::QuadMesh;
use crate::quality::QuadQuality;
use glam::{DVec2, DVec3};
use std::fmt::Write as _;
use std::io::Write;

/// One panel of the picture.
pub struct Panel<'a> {
    pub title: String,
    pub mesh: &'a QuadMesh,
    pub quality: &'a [QuadQuality],
}

/// Viridis, sampled at nine stops (perceptually uniform, readable in grey and by most colour-blind
/// readers).
const VIRIDIS: [(f64, [u8; 3]); 9] = [
    (0.0, [0x44, 0x01, 0x54]),
    (0.125, [0x47, 0x2d, 0x7b]),
    (0.25, [0x3b, 0x52, 0x8b]),
    (0.375, [0x2c, 0x72, 0x8e]),
    (0.5, [0x21, 0x91, 0x8c]),
    (0.625, [0x28, 0xae, 0x80]),
    (0.75, [0x5e, 0xc9, 0x62]),
    (0.875, [0xad, 0xdc, 0x30]),
    (1.0, [0xfd, 0xe7, 0x25]),
];

/// RGB of distortion `d`: viridis over [0, 1]; inverted elements (d < 0) are red.
pub fn viridis(d: f64) -> [u8; 3] {
    if d.is_nan() || d < 0.0 {
        return [0xd6, 0x27, 0x28];
    }
    let d = d.min(1.0);
    let k = VIRIDIS
        .windows(2)
        .position(|w| d <= w[1].0)
        .unwrap_or(VIRIDIS.len() - 2);
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let l = (d - a.0) / (b.0 - a.0);
    std::array::from_fn(|i| (a.1[i] as f64 + (b.1[i] as f64 - a.1[i] as f64) * l).round() as u8)
}

/// The same colour as `#rrggbb`.
pub fn colour(d: f64) -> String {
    let c = viridis(d);
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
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

/// Write the panels side by side, each seen orthographically along `-view` (default: the first
/// panel's mean normal), at one common scale.
pub fn write(panels: &[Panel], view: Option<DVec3>, out: &mut dyn Write) -> std::io::Result<()> {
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
    for p in panels {
        for x in &p.mesh.nodes {
            lo = lo.min(to2(*x));
            hi = hi.max(to2(*x));
        }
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
    let width = margin + panels.len() as f64 * (pw + margin) + legend_w;
    let lh = ph.clamp(120.0, 260.0);
    let height = (title_h + ph + 2.0 * margin).max(title_h + margin + lh + 60.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (k, p) in panels.iter().enumerate() {
        let ox = margin + k as f64 * (pw + margin);
        let oy = title_h + margin;
        let xy = |q: DVec3| {
            let v = to2(q) - lo;
            (ox + v.x * scale, oy + (ext.y - v.y) * scale)
        };
        let min_d = p
            .quality
            .iter()
            .map(|q| q.distortion)
            .fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="15">{} — min D {:.3}</text>"#,
            ox,
            margin + 8.0,
            xml_escape(&p.title),
            if min_d.is_finite() { min_d } else { 0.0 }
        );
        let _ = writeln!(
            s,
            r##"<g class="mesh" stroke="#1a1a1a" stroke-width="0.35">"##
        );
        // painter's order: farthest first; quads are elements 0.., triangles follow
        let nq = p.mesh.quads.len();
        let corners = |k: usize| -> Vec<DVec3> {
            if k < nq {
                p.mesh.quad_points(k).to_vec()
            } else {
                p.mesh.tris[k - nq]
                    .iter()
                    .map(|&i| p.mesh.nodes[i])
                    .collect()
            }
        };
        let mut order: Vec<usize> = (0..nq + p.mesh.tris.len()).collect();
        let depth = |k: usize| {
            let c = corners(k);
            c.iter().map(|x| x.dot(n)).sum::<f64>() / c.len() as f64
        };
        let keys: Vec<f64> = order.iter().map(|&k| depth(k)).collect();
        order.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
        for qk in order {
            let c = corners(qk);
            let pts: Vec<String> = c
                .iter()
                .map(|&x| {
                    let (a, b) = xy(x);
                    format!("{a:.2},{b:.2}")
                })
                .collect();
            if qk < nq {
                let d = p.quality.get(qk).map(|q| q.distortion).unwrap_or(0.0);
                let _ = writeln!(
                    s,
                    r#"<polygon class="quad" points="{}" fill="{}"><title>element {} D {:.3}</title></polygon>"#,
                    pts.join(" "),
                    colour(d),
                    qk,
                    d
                );
            } else {
                let t = &p.mesh.tris[qk - nq];
                let up = t.iter().map(|&i| p.mesh.normals[i]).sum::<DVec3>();
                let sj = crate::quality::tri_quality(&[c[0], c[1], c[2]], Some(up)).scaled_jacobian;
                let _ = writeln!(
                    s,
                    r#"<polygon class="tri" points="{}" fill="{}"><title>triangle {} scaled Jacobian {:.3}</title></polygon>"#,
                    pts.join(" "),
                    colour(sj),
                    qk,
                    sj
                );
            }
        }
        let _ = writeln!(s, "</g>");
        for w in &p.mesh.welds {
            let (a, b) = xy(w.position);
            let (na, nb) = xy(p.mesh.nodes[w.node]);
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
    // legend
    let lx = width - legend_w + 10.0;
    let ly = title_h + margin;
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
    let _ = writeln!(s, "</svg>");
    out.write_all(s.as_bytes())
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
