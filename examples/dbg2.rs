use truck_modeling::{builder, Point3, Wire};
fn rounded(a: f64, b: f64, r: f64) -> Wire {
    let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let pts = [p(-a + r, -b), p(a - r, -b), p(a, -b + r), p(a, b - r), p(a - r, b), p(-a + r, b), p(-a, b - r), p(-a, -b + r)];
    let mids = [p(a - r + r * c, -b + r - r * c), p(a - r + r * c, b - r + r * c), p(-a + r - r * c, b - r + r * c), p(-a + r - r * c, -b + r - r * c)];
    let v: Vec<_> = pts.iter().map(|&q| builder::vertex(q)).collect();
    (0..4).flat_map(|k| { let line = builder::line(&v[2 * k], &v[2 * k + 1]); let arc = builder::circle_arc(&v[2 * k + 1], &v[(2 * k + 2) % 8], mids[k]); [line, arc] }).collect()
}
fn main() {
    let v: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().unwrap()).collect();
    let (a, b, r, width, size) = (v[0], v[0] * v[1], v[2], v[3], v[4]);
    let hole = rounded(a - width, b - width, (r - width).max(2.0)).inverse();
    let face = weldmap::model::Face::from_truck(&builder::try_attach_plane(&[rounded(a, b, r), hole]).unwrap(), 0);
    let opts = weldmap::MeshOptions { size: Some(size), method: weldmap::Method::Constrained, ..Default::default() };
    let s = weldmap::mesh_shell(&[&face], &[], &opts).unwrap();
    for r in &s.reports { println!("{:?} {:?} {:?} {:?} {:?}", r.block, r.layout, r.counts, r.washers, r.warnings); }
    for e in &s.failed { println!("failed: {e}"); }
    let q = s.mesh.quad_quality();
    let panel = weldmap::svg::Panel { title: "ring".into(), mesh: &s.mesh, quality: &q };
    weldmap::svg::write(&[panel], None, &mut std::fs::File::create("/tmp/ring.svg").unwrap()).unwrap();
}
