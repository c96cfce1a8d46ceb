//! Every problem of a design file is reported at once, each with its key and
//! line; unknown keys come with the closest known key of their section.

use aperture_io::{design, multiaperture, Diagnostic, DiagnosticKind};
use std::path::Path;

fn design_problems(text: &str) -> Vec<Diagnostic> {
    design::parse(text, Path::new("."), "t").expect_err("the design should be refused")
}

fn find<'a>(problems: &'a [Diagnostic], key: &str) -> &'a Diagnostic {
    problems
        .iter()
        .find(|p| p.key == key)
        .unwrap_or_else(|| panic!("no problem for {key} in {problems:#?}"))
}

#[test]
fn a_typo_a_bad_f_number_and_a_bad_shape_are_all_reported() {
    let text = "[optics]\nwavelength_nm = 550\nfocal_lenght_mm = 50\nf_number = -2\n\n[pupil]\nshape = \"hexagon\"\n";
    let p = design_problems(text);
    assert_eq!(p.len(), 3, "{p:#?}");
    let typo = find(&p, "optics.focal_lenght_mm");
    assert_eq!(typo.line, Some(3));
    assert_eq!(typo.suggestion(), Some("focal_length_mm"));
    assert!(
        typo.to_string().contains("did you mean `focal_length_mm`?"),
        "{typo}"
    );
    let f = find(&p, "optics.f_number");
    assert_eq!(f.line, Some(4));
    assert!(
        matches!(&f.kind, DiagnosticKind::OutOfRange { value, .. } if value == "-2"),
        "{f:?}"
    );
    let shape = find(&p, "pupil.shape");
    assert_eq!(shape.line, Some(7));
    assert!(shape.message.contains("hexagon"), "{shape}");
    // in the order of the file
    let lines: Vec<_> = p.iter().map(|d| d.line).collect();
    assert_eq!(lines, vec![Some(3), Some(4), Some(7)]);
}

#[test]
fn unknown_keys_and_wrong_types_in_every_section_are_listed() {
    let text = "name = \"x\"\ncolour = 1\n[optics]\nwavelength_nm = 550\nfocal_length_mm = 50\nf_number = 2\n[pupil]\nshape = \"circle\"\nobscuraton = 0.2\n[[pupil.phase]]\nkind = \"defocus\"\nw20_wave = 0.5\n[sampling]\npupil_samples = \"many\"\n[detector]\npixel_pitch_um = 3\nfill_factr = 0.5\n[analysis]\nmtf_frequency = [1]\n[edof]\nfocus = 2\n";
    let p = design_problems(text);
    let expect = [
        ("colour", 2, None),
        ("pupil.obscuraton", 9, Some("obscuration")),
        ("pupil.phase[0].w20_wave", 12, Some("w20_waves")),
        ("sampling.pupil_samples", 14, None),
        ("detector.fill_factr", 17, Some("fill_factor")),
        ("analysis.mtf_frequency", 19, None),
        ("edof.focus", 21, Some("focus_m")),
    ];
    for (key, line, suggestion) in expect {
        let d = find(&p, key);
        assert_eq!(d.line, Some(line), "{d}");
        if suggestion.is_some() {
            assert_eq!(d.suggestion(), suggestion, "{d}");
        }
    }
    assert!(matches!(
        find(&p, "sampling.pupil_samples").kind,
        DiagnosticKind::WrongType { .. }
    ));
    // the phase term's missing w20_waves is reported once, as the suggestion
    assert!(
        p.iter().all(|d| d.key != "pupil.phase[0].w20_waves"),
        "{p:#?}"
    );
}

#[test]
fn a_missing_required_key_is_reported_with_the_section_line() {
    let p = design_problems(
        "[optics]\nwavelength_nm = 550\nf_number = 2\n[pupil]\nshape = \"circle\"\n",
    );
    let d = find(&p, "optics.focal_length_mm");
    assert_eq!(d.line, Some(1));
    assert!(matches!(d.kind, DiagnosticKind::Missing { .. }));
    let p = design_problems("[pupil]\nshape = \"circle\"\n");
    assert!(matches!(
        find(&p, "optics").kind,
        DiagnosticKind::Missing { .. }
    ));
}

#[test]
fn a_syntax_error_is_one_problem_with_its_line() {
    let p = design_problems("[optics]\nwavelength_nm = = 550\n");
    assert_eq!(p.len(), 1);
    assert_eq!(p[0].line, Some(2));
    assert_eq!(p[0].kind, DiagnosticKind::Syntax);
    // a duplicate key names the key
    let p = design_problems("[optics]\nwavelength_nm = 550\nwavelength_nm = 600\n");
    assert_eq!(p[0].key, "optics.wavelength_nm", "{p:?}");
    assert_eq!(p[0].line, Some(3));
}

#[test]
fn a_good_design_still_parses() {
    let text = "[optics]\nwavelength_nm = 550\nfocal_length_mm = 50\nf_number = 2\n[pupil]\nshape = \"annulus\"\nobscuration = 0.3\n[[pupil.phase]]\nkind = \"cubic\"\nalpha_waves = 5\n[detector]\npixel_pitch_um = 3.45\n";
    let d = design::parse(text, Path::new("."), "t").unwrap();
    assert_eq!(d.system.pupil.phase.len(), 1);
    assert!((d.system.focal_length_m - 0.05).abs() < 1e-15);
}

#[test]
fn a_multiaperture_file_reports_every_problem_with_suggestions() {
    let text = "[multiaperture]\napertures_per_axis = 0\nmagnifcation = 0.25\npixel_pitch_lambda_fnum = \"wide\"\nsnr_db = 500\n[camera]\nfocal_length_mm = 20\nf_number = 2\nwavelenght_nm = 550\n";
    let p = multiaperture::parse(text, "t").expect_err("should be refused");
    let m = find(&p, "multiaperture.magnifcation");
    assert_eq!(m.line, Some(3));
    assert_eq!(m.suggestion(), Some("magnification"));
    assert_eq!(find(&p, "multiaperture.apertures_per_axis").line, Some(2));
    assert!(matches!(
        find(&p, "multiaperture.pixel_pitch_lambda_fnum").kind,
        DiagnosticKind::WrongType { .. }
    ));
    assert_eq!(find(&p, "multiaperture.snr_db").line, Some(5));
    let w = find(&p, "camera.wavelenght_nm");
    assert_eq!(w.line, Some(9));
    assert_eq!(w.suggestion(), Some("wavelength_nm"));
    // suggested keys are not reported missing a second time; the wrongly
    // typed one neither
    assert_eq!(p.len(), 5, "{p:#?}");
}

#[test]
fn physical_bounds_refuse_unit_slips_and_print_extreme_numbers_in_exponent_form() {
    // 1e-300 nm would underflow λ·N to 0 and put NaN in the MTF table
    let cases = [
        (
            "wavelength_nm = 1e-300",
            "optics.wavelength_nm",
            "1e-300 is out of range: 1 to 1e7 nm",
        ),
        (
            "wavelength_nm = 5e8",
            "optics.wavelength_nm",
            "500000000 is out of range",
        ),
        (
            "wavelengths_nm = [550, 0.5]",
            "optics.wavelengths_nm",
            "0.5 is out of range: every wavelength in 1 to 1e7 nm",
        ),
        (
            "focal_length_mm = 1e-9",
            "optics.focal_length_mm",
            "1e-9 is out of range: 1e-3 to 1e7 mm",
        ),
        (
            "f_number = 1e300",
            "optics.f_number",
            "1e300 is out of range: 0.5 to 10000",
        ),
    ];
    for (line, key, text) in cases {
        let mut t = String::from("[optics]\n");
        for base in [
            "wavelength_nm = 550",
            "focal_length_mm = 50",
            "f_number = 2",
        ] {
            let k = base.split(' ').next().unwrap();
            let own = line.split(' ').next().unwrap();
            let clash = k == own || (own == "wavelengths_nm" && k == "wavelength_nm");
            if !clash {
                t.push_str(base);
                t.push('\n');
            }
        }
        t.push_str(line);
        t.push_str("\n[pupil]\nshape = \"circle\"\n");
        let p = design_problems(&t);
        let d = find(&p, key);
        assert!(d.message.contains(text), "{line}: {d}");
    }
}

#[test]
fn a_cassi_band_list_of_the_wrong_form_is_refused_with_the_two_accepted_forms() {
    let head = "[cassi]\nrows = 16\ncolumns = 16\n";
    let refuse = |bands: &str| {
        let t = format!("{head}bands_nm = {bands}\n");
        let p = aperture_io::cassi::parse(&t, "t", Path::new(".")).expect_err(bands);
        find(&p, "cassi.bands_nm").message.clone()
    };
    let fraction = {
        let t = format!("{head}bands_nm = {{ start = 450, stop = 650, count = 2.5 }}\n");
        let p = aperture_io::cassi::parse(&t, "t", Path::new(".")).expect_err("2.5 bands");
        find(&p, "cassi.bands_nm.count").message.clone()
    };
    assert!(fraction.contains("a whole number"), "{fraction}");
    for bands in ["{ start = 450, stop = 650 }", "\"450:650:28\""] {
        let m = refuse(bands);
        assert!(
            m.contains("is not a band list") && m.contains("count = 28"),
            "{m}"
        );
    }
}
