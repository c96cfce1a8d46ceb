//! A negative number after a numeric flag is that flag's value, so the
//! command's own check answers (naming the flag, the value and the range)
//! instead of the parser's "unexpected argument".

mod common;
use common::{aperture_in, tmp};

#[test]
fn a_negative_value_reaches_the_flags_own_check() {
    let dir = tmp();
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                "dof",
                "--focal-length-mm",
                "50",
                "--f-number",
                "-2",
                "--coc-um",
                "5",
            ],
            "invalid --f-number = -2",
        ),
        (
            &[
                "dof",
                "--focal-length-mm",
                "50",
                "--f-number",
                "2",
                "--coc-um",
                "5",
                "--focus-m",
                "-1",
            ],
            "invalid --focus-m = -1",
        ),
        (
            &[
                "lens-scale",
                "examples/singlet_lac9.toml",
                "--scales",
                "1",
                "--f-numbers",
                "-4,8",
            ],
            "invalid --f-numbers = [-4.0, 8.0]",
        ),
    ];
    for (args, text) in cases {
        let mut a: Vec<String> = args.iter().map(ToString::to_string).collect();
        if a[0] == "lens-scale" {
            a[1] = common::example("singlet_lac9.toml").display().to_string();
        }
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let r = aperture_in(dir.path(), &a);
        r.expect_code(2);
        assert!(r.stderr.contains(text), "{args:?}: {}", r.stderr);
        assert!(!r.stderr.contains("unexpected argument"), "{}", r.stderr);
    }
}
