//! Write the colour legend of the SVG and glTF pictures (README, `docs/colour_legend.svg`):
//! `cargo run --example colour_legend -- docs/colour_legend.svg`.

fn main() -> std::io::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/colour_legend.svg".into());
    std::fs::write(&path, weldmap::svg::legend_picture())?;
    println!("wrote {path}");
    Ok(())
}
