//! PSF and MTF through focus of a design, as library calls:
//! `cargo run --release -p aperture-workflows --example psf_through_focus`.

use aperture_io::design::parse;
use aperture_workflows::psf::{psf, PsfSpec};
use aperture_workflows::through_focus::{through_focus, Planes, Range, ThroughFocusSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let text = include_str!("../../../examples/cubic_f2.toml");
    let design = parse(text, std::path::Path::new("."), "cubic_f2")
        .map_err(|problems| format!("{problems:?}"))?;
    let at_focus = psf(&PsfSpec {
        design: design.clone(),
        max_memory_gb: 2.0,
    })?;
    println!(
        "{}: Strehl {:.4} at focus",
        design.name, at_focus.summary.strehl
    );
    for m in &at_focus.summary.mtf_at {
        println!(
            "  MTF at {:.0} cycles/mm: x {:.3}, y {:.3}",
            m.freq_cyc_per_mm, m.mtf_x, m.mtf_y
        );
    }
    let planes = Planes::W20Waves(Range {
        start: -2.0,
        stop: 2.0,
        count: 9,
    });
    let focus = through_focus(&ThroughFocusSpec {
        w20_waves: planes.w20_waves(&design),
        design,
        max_memory_gb: 2.0,
    })?;
    for row in &focus.rows {
        let mtf_x: Vec<String> = row.mtf_xy.iter().map(|(x, _)| format!("{x:.3}")).collect();
        println!(
            "W20 {:+.2}  Strehl {:.4}  MTF x {}",
            row.w20_waves,
            row.strehl,
            mtf_x.join(" ")
        );
    }
    Ok(())
}
