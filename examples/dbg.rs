fn main() {
    let args: Vec<String> = std::env::args().collect();
    let outline = match args[1].as_str() {
        "quad" => weldmap::panels::Outline::Quad,
        "rounded" => weldmap::panels::Outline::Rounded,
        "door" => weldmap::panels::Outline::Door,
        "l" => weldmap::panels::Outline::L,
        _ => weldmap::panels::Outline::T,
    };
    let seed: u64 = args[2].parse().unwrap();
    let p = weldmap::panels::panel(seed, Some(outline));
    println!("{:?}", p);
    for h in &p.holes {
        println!(
            "  hole {:?} r {:.2} l {:.2} at {:?}",
            h.kind, h.radius, h.half_length, h.centre
        );
    }
    let opts = weldmap::MeshOptions {
        size: Some(p.size),
        method: weldmap::Method::Constrained,
        fallback: if std::env::var("TRI").is_ok() {
            weldmap::options::Fallback::Tri
        } else {
            weldmap::options::Fallback::Quad
        },
        ..Default::default()
    };
    match weldmap::mesh_shell(&[&p.face], &p.welds, &opts) {
        Ok(s) => {
            println!(
                "quads {} tris {} failing {}",
                s.mesh.quads.len(),
                s.mesh.tris.len(),
                s.summary.failing_any
            );
            for r in &s.reports {
                println!("  {:?} {:?} {:?}", r.block, r.layout, r.warnings);
            }
            if args.len() > 3 {
                let mut f = std::fs::File::create(&args[3]).unwrap();
                let q = s.mesh.quad_quality();
                let panel = weldmap::svg::Panel {
                    title: format!("{:?}", p),
                    mesh: &s.mesh,
                    quality: &q,
                };
                weldmap::svg::write(&[panel], None, &mut f).ok();
            }
        }
        Err(e) => println!("error {e}"),
    }
}
