//! The colour map of quality pictures, shared by the SVG and glTF writers: viridis over
//! [0, 1], red for inverted elements. Quads are coloured by distortion D; triangles of filled
//! faces on their own scale, their smallest angle from 20° (0) to 60° (1)
//! ([`triangle_value`]). `docs/colour_legend.svg` shows both.

/// Viridis, sampled at nine stops (perceptually uniform, readable in grey and by most colour-blind
/// readers).
pub const VIRIDIS: [(f64, [u8; 3]); 9] = [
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
    // + 0.5 and truncation: round() of a value in [0, 255] without a libm call
    std::array::from_fn(|i| (a.1[i] as f64 + (b.1[i] as f64 - a.1[i] as f64) * l + 0.5) as u8)
}

/// The same colour as `#rrggbb`.
pub fn colour(d: f64) -> String {
    let c = viridis(d);
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The smallest angles that map to 0 and 1 on a fill triangle's colour scale (the default
/// min-angle limit, and the equilateral triangle).
pub const TRIANGLE_ANGLES: (f64, f64) = (20.0, 60.0);

/// A fill triangle's colour value: its smallest angle on [`TRIANGLE_ANGLES`] as [0, 1], -1
/// (red) when it is inverted. D has no triangle form, and a triangle's scaled Jacobian on D's
/// scale makes good triangles look middling.
pub fn triangle_value(q: &crate::mesh::quality::TriQuality) -> f64 {
    if q.scaled_jacobian.is_nan() || q.scaled_jacobian <= 0.0 {
        return -1.0;
    }
    let (lo, hi) = TRIANGLE_ANGLES;
    ((q.min_angle_deg - lo) / (hi - lo)).clamp(0.0, 1.0)
}
