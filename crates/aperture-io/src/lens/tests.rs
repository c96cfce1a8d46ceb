use super::{is_lens_design, parse};
use aperture_lens::paraxial::first_order;

const COOKE: &str = r#"name = "cooke_triplet"
[lens]
entrance_pupil_diameter_mm = 10
field_angles_deg = [0, 14, 20]
wavelengths_nm = [480, 550, 650]
object_distance_mm = inf
[[lens.surface]]
radius_mm = 22.01359
thickness_mm = 3.25896
material = "SK16-HIKARI"
[[lens.surface]]
radius_mm = -435.76044
thickness_mm = 6.00755
material = "air"
[[lens.surface]]
radius_mm = -22.21328
thickness_mm = 0.99997
material = "F2"
[[lens.surface]]
radius_mm = 20.29192
thickness_mm = 4.75041
material = "air"
stop = true
[[lens.surface]]
radius_mm = 79.68360
thickness_mm = 2.95208
material = "SK16-HIKARI"
[[lens.surface]]
radius_mm = -18.39533
thickness_mm = 42.20778
material = "air"
"#;

#[test]
fn the_cooke_triplet_parses_with_its_defaults() {
    assert!(is_lens_design(COOKE));
    let d = parse(COOKE, "x").unwrap();
    assert_eq!(d.name, "cooke_triplet");
    assert_eq!(d.lens.surfaces.len(), 6);
    assert_eq!(d.lens.stop, 3);
    assert_eq!(d.lens.primary_wavelength_nm, 550.0);
    let fo = first_order(&d.lens, 550.0).unwrap();
    assert!((fo.efl_mm - 49.99978).abs() < 1e-3);
}

#[test]
fn inf_radius_index_and_omitted_image_distance() {
    let t = "[lens]\nentrance_pupil_diameter_mm = 10\n[[lens.surface]]\nradius_mm = 51.68\nthickness_mm = 5\nindex = 1.5168\nstop = true\n[[lens.surface]]\nradius_mm = inf\nmaterial = \"air\"\n";
    let d = parse(t, "plano").unwrap();
    assert_eq!(d.name, "plano");
    assert!(d.lens.image_solved);
    let fo = first_order(&d.lens, 587.5618).unwrap();
    // plano-convex: f = R/(n − 1)
    assert!((fo.efl_mm - 51.68 / 0.5168).abs() < 1e-9);
}

#[test]
fn every_problem_is_reported_with_key_and_line() {
    let t = COOKE
        .replace("material = \"F2\"", "material = \"F3\"")
        .replace("thickness_mm = 2.95208", "thickness_mm = -2.95208")
        .replace("radius_mm = -435.76044", "radius_mm = 0\nradius = 1");
    let e = parse(&t, "x").unwrap_err();
    let keys: Vec<(&str, Option<usize>)> = e.iter().map(|d| (d.key.as_str(), d.line)).collect();
    assert!(
        keys.contains(&("lens.surface[2].radius_mm", Some(12))),
        "{keys:?}"
    );
    assert!(
        keys.contains(&("lens.surface[2].radius", Some(13))),
        "{keys:?}"
    );
    assert!(
        keys.contains(&("lens.surface[3].material", Some(19))),
        "{keys:?}"
    );
    assert!(
        keys.contains(&("lens.surface[5].thickness_mm", Some(27))),
        "{keys:?}"
    );
    let glass = e
        .iter()
        .find(|d| d.key == "lens.surface[3].material")
        .unwrap();
    assert!(glass.message.contains("N-BK7") && glass.message.contains("F3"));
    let typo = e
        .iter()
        .find(|d| d.key == "lens.surface[2].radius")
        .unwrap();
    assert_eq!(typo.suggestion(), Some("radius_mm"));
    // without its stop the file has one more problem, reported with the others
    let e = parse(&t.replace("stop = true\n", ""), "x").unwrap_err();
    assert!(e.iter().any(|d| d.key == "lens.surface.stop"), "{e:?}");
    assert!(
        e.iter().any(|d| d.key == "lens.surface[3].material"),
        "{e:?}"
    );
}

#[test]
fn stop_count_and_missing_keys() {
    let no_stop = COOKE.replace("stop = true\n", "");
    let e = parse(&no_stop, "x").unwrap_err();
    assert_eq!(e[0].key, "lens.surface.stop");
    assert!(e[0].message.contains("0 stop surfaces"), "{}", e[0].message);
    let two = COOKE.replace(
        "thickness_mm = 3.25896\n",
        "thickness_mm = 3.25896\nstop = true\n",
    );
    let e = parse(&two, "x").unwrap_err();
    // placed at the header of the second stop surface
    assert_eq!(e[0].line, Some(20), "{e:?}");
    let e = parse("[lens]\nwavelengths_nm = []\n", "x").unwrap_err();
    let keys: Vec<&str> = e.iter().map(|d| d.key.as_str()).collect();
    assert!(
        keys.contains(&"lens.entrance_pupil_diameter_mm"),
        "{keys:?}"
    );
    assert!(keys.contains(&"lens.wavelengths_nm"), "{keys:?}");
    assert!(keys.contains(&"lens.surface"), "{keys:?}");
}

#[test]
fn spectral_weights_default_to_equal_and_must_match_the_wavelengths() {
    assert_eq!(parse(COOKE, "x").unwrap().weights, vec![1.0; 3]);
    let with = COOKE.replace(
        "object_distance_mm = inf",
        "object_distance_mm = inf\nweights = [1, 2, 0.5]",
    );
    assert_eq!(parse(&with, "x").unwrap().weights, vec![1.0, 2.0, 0.5]);
    let two = COOKE.replace(
        "object_distance_mm = inf",
        "object_distance_mm = inf\nweights = [1, 2]",
    );
    let e = parse(&two, "x").unwrap_err();
    assert!(
        e.iter()
            .any(|d| d.key == "lens.weights"
                && d.to_string().contains("2 weights for 3 wavelengths")),
        "{e:?}"
    );
    let neg = COOKE.replace(
        "object_distance_mm = inf",
        "object_distance_mm = inf\nweights = [1, -2, 1]",
    );
    let e = parse(&neg, "x").unwrap_err();
    assert!(e.iter().any(|d| d.key == "lens.weights"), "{e:?}");
}

#[test]
fn aim_is_stop_by_default_paraxial_on_request_and_checked() {
    use aperture_lens::prescription::Aim;
    assert_eq!(parse(COOKE, "x").unwrap().lens.aim, Aim::Stop);
    let par = COOKE.replace(
        "object_distance_mm = inf",
        "object_distance_mm = inf\naim = \"paraxial\"",
    );
    assert_eq!(parse(&par, "x").unwrap().lens.aim, Aim::Paraxial);
    let bad = COOKE.replace(
        "object_distance_mm = inf",
        "object_distance_mm = inf\naim = \"chief\"",
    );
    let e = parse(&bad, "x").unwrap_err();
    assert!(
        e.iter().any(|d| d.key == "lens.aim" && d.line == Some(7)),
        "{e:?}"
    );
}
