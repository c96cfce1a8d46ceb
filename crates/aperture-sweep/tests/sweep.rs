//! The sweep's bookkeeping: point order, zipped axes, the Latin hypercube,
//! seeds, validation before work, resume after a torn record, merge.

use aperture_sweep::merge::merge;
use aperture_sweep::points::{all, count, point, point_seed, validate_all};
use aperture_sweep::shard::{run, Shard};
use aperture_sweep::store::records_dir;
use aperture_sweep::{SweepError, SweepSpec};
use aperture_workflows::Silent;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn spec(body: &str) -> Result<SweepSpec, SweepError> {
    SweepSpec::parse(
        &format!("base = \"clear_f2.toml\"\n{body}"),
        &examples(),
        "test.toml",
    )
}

fn num(v: &toml::Value) -> f64 {
    v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap()
}

#[test]
fn the_grid_is_row_major_with_the_last_axis_fastest() {
    let s = spec("command = \"validate\"\n[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, 4.0]\n[[axis]]\nkey = \"optics.wavelength_nm\"\nrange = { start = 450, stop = 650, count = 3 }\n").unwrap();
    assert_eq!(count(&s), 6);
    let got: Vec<(f64, f64)> = all(&s)
        .iter()
        .map(|p| (num(&p.values[0].1), num(&p.values[1].1)))
        .collect();
    assert_eq!(
        got,
        [
            (2.0, 450.0),
            (2.0, 550.0),
            (2.0, 650.0),
            (4.0, 450.0),
            (4.0, 550.0),
            (4.0, 650.0)
        ]
    );
    // an integer range stays integer (keys such as pupil_samples need it)
    assert!(all(&s)[1].values[1].1.is_integer());
}

#[test]
fn zipped_axes_vary_together_and_log_ranges_are_geometric() {
    let s = spec("command = \"validate\"\n[[axis]]\nkey = \"optics.f_number\"\nrange = { start = 2.0, stop = 8.0, count = 3 }\nlog = true\nzip = true\n[[axis]]\nkey = \"optics.focal_length_mm\"\nvalues = [25.0, 50.0, 100.0]\nzip = true\n").unwrap();
    assert_eq!(count(&s), 3);
    let got: Vec<(f64, f64)> = all(&s)
        .iter()
        .map(|p| (num(&p.values[0].1), num(&p.values[1].1)))
        .collect();
    for ((n, f), (en, ef)) in got.iter().zip([(2.0, 25.0), (4.0, 50.0), (8.0, 100.0)]) {
        assert!((n - en).abs() < 1e-12 && *f == ef, "{got:?}");
    }
    let e = spec("command = \"validate\"\n[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, 4.0]\nzip = true\n[[axis]]\nkey = \"optics.focal_length_mm\"\nvalues = [25.0]\nzip = true\n").unwrap_err();
    assert!(e.to_string().contains("same number of values"), "{e}");
}

#[test]
fn a_latin_hypercube_puts_one_point_in_every_stratum_of_every_axis() {
    let n = 50;
    let s = spec(&format!("command = \"validate\"\n[sample]\nkind = \"latin-hypercube\"\ncount = {n}\nseed = 3\n[[axis]]\nkey = \"optics.f_number\"\nrange = {{ start = 2.0, stop = 12.0 }}\n[[axis]]\nkey = \"optics.wavelength_nm\"\nrange = {{ start = 400.0, stop = 700.0 }}\n")).unwrap();
    let pts = all(&s);
    assert_eq!(pts.len(), n);
    for (axis, (lo, hi)) in [(0usize, (2.0, 12.0)), (1, (400.0, 700.0))] {
        let mut strata: Vec<usize> = pts
            .iter()
            .map(|p| ((num(&p.values[axis].1) - lo) / (hi - lo) * n as f64) as usize)
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..n).collect::<Vec<_>>(), "axis {axis}");
    }
    // the two axes are not drawn in the same order
    let same = pts
        .iter()
        .filter(|p| {
            ((num(&p.values[0].1) - 2.0) / 10.0 * n as f64) as usize
                == ((num(&p.values[1].1) - 400.0) / 300.0 * n as f64) as usize
        })
        .count();
    assert!(
        same < n / 5,
        "{same} points share their stratum on both axes"
    );
    // a single point is the same as the walk's, and the draw is reproducible
    assert_eq!(point(&s, 17).unwrap(), pts[17]);
    let again = spec(&format!("command = \"validate\"\n[sample]\nkind = \"latin-hypercube\"\ncount = {n}\nseed = 3\n[[axis]]\nkey = \"optics.f_number\"\nrange = {{ start = 2.0, stop = 12.0 }}\n[[axis]]\nkey = \"optics.wavelength_nm\"\nrange = {{ start = 400.0, stop = 700.0 }}\n")).unwrap();
    assert_eq!(all(&again), pts);
}

#[test]
fn seeds_depend_on_the_index_and_the_sweep_seed_only() {
    let a = spec("command = \"validate\"\nseed = 9\n[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, 4.0, 8.0]\n").unwrap();
    let seeds: Vec<u64> = all(&a).iter().map(|p| p.seed).collect();
    assert_eq!(seeds, (0..3).map(|i| point_seed(9, i)).collect::<Vec<_>>());
    assert!(seeds[0] != seeds[1] && seeds[1] != seeds[2]);
    assert_ne!(point_seed(9, 0), point_seed(10, 0));
}

#[test]
fn bad_specs_name_the_key() {
    for (body, needle) in [
        ("command = \"psf\"\n[[axis]]\nkey = \"optics.f_number\"\nvalues = []\n", "axis[0].values: [] (an empty axis)"),
        ("command = \"fly\"\n", "command: \"fly\""),
        ("command = \"psf\"\n[[axis]]\nkey = \"optics.f_number\"\n", "axis[0]: no values"),
        ("command = \"psf\"\n[[axis]]\nkey = \"optics.f_number\"\nrange = { start = -1, stop = 2, count = 3 }\nlog = true\n", "positive ends"),
        ("command = \"psf\"\ncolour = 1\n", "unknown field"),
        ("command = \"psf\"\n[[axis]]\nkey = \"a.b\"\nvalues = [1]\n[[axis]]\nkey = \"a.b\"\nvalues = [2]\n", "also axis[0]'s"),
    ] {
        let e = spec(body).unwrap_err().to_string();
        assert!(e.contains(needle), "{body}: {e}");
    }
}

#[test]
fn every_point_is_validated_before_any_work_and_bad_points_are_named() {
    let s = spec("command = \"psf\"\n[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, -1.0, 4.0]\n[[axis]]\nkey = \"optics.wavelength_nm\"\nvalues = [550]\n").unwrap();
    let e = validate_all(&s).unwrap_err().to_string();
    assert!(e.starts_with("1 of 3 points are invalid"), "{e}");
    assert!(
        e.contains("point 1 (optics.f_number = -1.0, optics.wavelength_nm = 550)")
            && e.contains("optics.f_number"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    assert!(run(&s, dir.path(), Shard::ALL, 1, &Silent).is_err());
    assert!(
        !records_dir(dir.path()).exists(),
        "nothing may be written when a point is invalid"
    );
    let typo =
        spec("command = \"psf\"\n[[axis]]\nkey = \"optics.f_numbr\"\nvalues = [2.0]\n").unwrap();
    let e = validate_all(&typo).unwrap_err().to_string();
    assert!(
        e.contains("f_numbr") && e.contains("f_number"),
        "a misspelt key is refused with the known one: {e}"
    );
}

const SMALL: &str = "command = \"psf\"\n[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0, 4.0, 8.0]\n[[axis]]\nkey = \"sampling.pupil_samples\"\nvalues = [64]\n[[axis]]\nkey = \"sampling.padding\"\nvalues = [4]\n";

fn strip_seconds(csv: &str) -> String {
    csv.lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn shards_resume_after_a_torn_record_and_merge_to_the_whole_run() {
    let s = spec(SMALL).unwrap();
    let whole = tempfile::tempdir().unwrap();
    let r = run(&s, whole.path(), Shard::ALL, 2, &Silent).unwrap();
    assert_eq!((r.points, r.ran, r.already_done, r.failed), (3, 3, 0, 0));
    let want = merge(whole.path()).unwrap().csv();
    assert!(
        want.starts_with("index,optics.f_number,sampling.pupil_samples,sampling.padding,seed,"),
        "{want}"
    );
    assert!(
        want.lines().nth(1).unwrap().contains(",1.0,"),
        "the clear lens's Strehl is 1: {want}"
    );

    let sharded = tempfile::tempdir().unwrap();
    run(&s, sharded.path(), Shard { index: 0, count: 2 }, 1, &Silent).unwrap();
    let e = merge(sharded.path()).unwrap_err().to_string();
    assert!(e.contains("1 of 3 points have no record (1)"), "{e}");
    // a torn line, as a kill in the middle of a write leaves it
    let f = records_dir(sharded.path()).join("shard-1-of-2.jsonl");
    std::fs::write(&f, "{\"sweep\": \"0123").unwrap();
    let r = run(&s, sharded.path(), Shard { index: 1, count: 2 }, 1, &Silent).unwrap();
    assert_eq!((r.in_shard, r.ran), (1, 1));
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(
        !text.contains("\"sweep\": \"0123") && text.lines().count() == 1 && text.ends_with('\n'),
        "the torn line is cut off: {text}"
    );
    // run again: nothing left to do
    let r = run(&s, sharded.path(), Shard { index: 1, count: 2 }, 1, &Silent).unwrap();
    assert_eq!((r.already_done, r.ran), (1, 0));
    assert_eq!(
        strip_seconds(&merge(sharded.path()).unwrap().csv()),
        strip_seconds(&want)
    );
}

#[test]
fn another_sweeps_folder_is_refused() {
    let s = spec(SMALL).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), Shard { index: 0, count: 3 }, 1, &Silent).unwrap();
    let other = spec(&SMALL.replace("8.0", "5.6")).unwrap();
    let e = run(&other, dir.path(), Shard { index: 1, count: 3 }, 1, &Silent).unwrap_err();
    assert!(matches!(e, SweepError::Foreign { .. }), "{e}");
    assert!(e.to_string().contains("belongs to another sweep"), "{e}");
}

#[test]
fn through_focus_and_superres_points_report_their_figures() {
    let s = spec("command = \"through-focus\"\n[options]\nw20_waves = { start = -1, stop = 1, count = 3 }\n[[axis]]\nkey = \"sampling.pupil_samples\"\nvalues = [64]\n").unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), Shard::ALL, 1, &Silent).unwrap();
    let t = merge(dir.path()).unwrap();
    let col = |name: &str| {
        t.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}: {:?}", t.header))
    };
    assert_eq!(
        t.rows[0][col("best_focus_w20_waves")],
        aperture_sweep::metrics::Cell::Float(0.0)
    );
    assert_eq!(
        t.rows[0][col("planes")],
        aperture_sweep::metrics::Cell::Int(3)
    );

    let ma = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let text = "base = \"tombo.toml\"\ncommand = \"superres\"\n[options]\nscene_size = 256\n[[axis]]\nkey = \"multiaperture.snr_db\"\nvalues = [20, 40]\n";
    let s = SweepSpec::parse(text, &ma, "sr.toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), Shard::ALL, 2, &Silent).unwrap();
    let t = merge(dir.path()).unwrap();
    let col = |name: &str| {
        t.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}: {:?}", t.header))
    };
    let f = |r: usize, c: &str| match &t.rows[r][col(c)] {
        aperture_sweep::metrics::Cell::Float(x) => *x,
        other => panic!("{c}: {other:?}"),
    };
    // 20 dB more SNR: a tenth of the noise, a better reconstruction, and
    // the estimated noise σ follows (within the estimator's few per cent)
    assert!(
        f(1, "psnr_db") > f(0, "psnr_db") + 1.0,
        "{} vs {}",
        f(1, "psnr_db"),
        f(0, "psnr_db")
    );
    assert!(f(1, "gain_over_bicubic_db") > 0.0);
    let ratio = f(0, "noise_sigma") / f(1, "noise_sigma");
    assert!((ratio - 10.0).abs() < 1.5, "σ(20 dB)/σ(40 dB) = {ratio}");
    // an imaging base is refused before anything runs
    let bad = spec("command = \"superres\"\n[[axis]]\nkey = \"optics.f_number\"\nvalues = [2.0]\n")
        .unwrap();
    assert!(validate_all(&bad)
        .unwrap_err()
        .to_string()
        .contains("needs a multiaperture design"));
}
