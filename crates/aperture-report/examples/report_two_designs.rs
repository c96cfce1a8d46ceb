//! The architect's report of two designs, built without the command line and
//! written into a folder (default `report_two_designs` in the system's temp
//! folder): `cargo run --release -p aperture-report --example report_two_designs [DIR]`.

use aperture_io::design::parse;
use aperture_report::{build_report, ReportSpec};
use aperture_workflows::Silent;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut designs = Vec::new();
    for (name, text) in [
        ("clear_f2", include_str!("../../../examples/clear_f2.toml")),
        ("cubic_f2", include_str!("../../../examples/cubic_f2.toml")),
    ] {
        let d = parse(text, std::path::Path::new("."), name).map_err(|p| format!("{p:?}"))?;
        designs.push(d);
    }
    let spec = ReportSpec::new(designs, Vec::new(), 4.0)?;
    let report = build_report(&spec, Vec::new(), &Silent)?;
    let dir = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("report_two_designs"));
    std::fs::create_dir_all(&dir)?;
    for (name, bytes) in &report.files {
        std::fs::write(dir.join(name), bytes)?;
    }
    std::fs::write(
        dir.join("report.json"),
        serde_json::to_string_pretty(&report.json)?,
    )?;
    std::fs::write(dir.join("index.html"), &report.html)?;
    for line in &report.console {
        println!("{line}");
    }
    println!("report written to {}", dir.join("index.html").display());
    Ok(())
}
