//! The workflows compute; they never touch files. Reading and writing belong
//! to aperture-io and the binary.

#[test]
fn workflows_do_no_file_io() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut stack = vec![src];
    let mut seen = 0;
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            seen += 1;
            for banned in [
                "std::fs",
                "File::",
                "aperture_io::atomic",
                "aperture_io::images",
                "aperture_io::arrays",
                "read_to_string",
                "aperture_io::design::load",
                "aperture_io::multiaperture::load",
            ] {
                assert!(
                    !text.contains(banned),
                    "{} uses {banned}: file I/O belongs to aperture-io and the binary",
                    path.display()
                );
            }
        }
    }
    assert!(seen >= 2, "the guard must see the sources");
}
