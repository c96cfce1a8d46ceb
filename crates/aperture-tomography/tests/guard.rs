//! The tomography crate stays pure maths: no file I/O, serde, plotting or
//! CLI crate among its dependencies, and no `std::fs` in its sources.

#[test]
fn tomography_depends_on_no_io_or_cli_crate_and_reads_no_files() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let manifest = std::fs::read_to_string(format!("{dir}/Cargo.toml")).unwrap();
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .unwrap()
        .split("\n[")
        .next()
        .unwrap();
    let names: Vec<&str> = deps
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(|l| l.split('=').next())
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .collect();
    assert!(
        names.contains(&"aperture"),
        "the guard must see the dependency list: {names:?}"
    );
    for banned in [
        "image",
        "tiff",
        "ndarray-npy",
        "serde",
        "serde_json",
        "toml",
        "clap",
        "anyhow",
        "aperture-io",
    ] {
        assert!(
            !names.contains(&banned),
            "aperture-tomography must not depend on {banned}"
        );
    }
    for entry in std::fs::read_dir(format!("{dir}/src")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(!text.contains("std::fs"), "{} uses std::fs", path.display());
    }
}
