//! The figures compute; they never touch files or draw. Writing belongs to
//! aperture-io and the binary, drawing to aperture-report.

#[test]
fn figures_do_no_file_io_and_no_plotting() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut seen = 0;
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        seen += 1;
        for banned in [
            "std::fs",
            "File::",
            "aperture_io",
            "plotters",
            "read_to_string",
            "println!",
        ] {
            assert!(!text.contains(banned), "{} uses {banned}", path.display());
        }
    }
    assert!(seen >= 5, "the guard must see the sources");
    let manifest = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"),
    )
    .unwrap();
    let deps = manifest.split("[dependencies]").nth(1).unwrap_or("");
    for banned in ["aperture-io", "plotters", "image", "clap", "serde_json"] {
        assert!(
            !deps.contains(&format!("{banned} =")),
            "depends on {banned}"
        );
    }
}
