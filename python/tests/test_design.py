"""aperture.Design: the CLI's schema and validation, from Python."""

from __future__ import annotations

import os
import pathlib
import subprocess

import pytest

import aperture
from conftest import EXAMPLES, REPO

GOOD = """
name = "t"
[optics]
wavelength_nm = 550
focal_length_mm = 50
f_number = 2
[pupil]
shape = "circle"
"""


def test_from_path_text_and_pathlike_agree():
    by_str = aperture.Design.from_toml(str(EXAMPLES / "clear_f2.toml"))
    by_path = aperture.Design.from_toml(EXAMPLES / "clear_f2.toml")
    by_text = aperture.Design.from_toml((EXAMPLES / "clear_f2.toml").read_text())
    assert by_str.name == by_path.name == "clear_f2"
    assert by_text.name == "clear_f2"  # the file sets name = "clear_f2"
    assert by_str.kind == "imaging"
    assert aperture.psf(by_text).strehl == aperture.psf(by_path).strehl


def test_multiaperture_kind():
    d = aperture.Design.from_toml(EXAMPLES / "tombo_analysis_a.toml")
    assert d.kind == "multiaperture"
    with pytest.raises(ValueError, match="imaging design"):
        aperture.psf(d)


def test_dict_round_trip_and_to_toml():
    d = aperture.Design.from_toml(GOOD)
    assert d.to_toml() == GOOD
    again = aperture.Design.from_dict(d.to_dict())
    assert again.to_dict() == d.to_dict()
    named = aperture.Design.from_dict(d.to_dict(), name="other")
    assert named.name == "other"


def test_with_changes_and_leaves_the_original():
    d = aperture.Design.from_toml(GOOD)
    slow = d.with_(f_number=2.8)
    assert slow.to_dict()["optics"]["f_number"] == 2.8
    assert d.to_dict()["optics"]["f_number"] == 2
    dotted = d.with_(**{"sampling.pupil_samples": 128})
    assert dotted.to_dict()["sampling"]["pupil_samples"] == 128
    merged = d.with_(optics={"wavelength_nm": 633})
    assert merged.to_dict()["optics"] == {"wavelength_nm": 633, "focal_length_mm": 50, "f_number": 2}
    # the PSF sample spacing λN/Q follows the change
    assert aperture.psf(slow.with_(sampling={"pupil_samples": 64})).sample_um == pytest.approx(0.55 * 2.8 / 2, rel=1e-12)


def test_with_unknown_key_names_the_fix():
    d = aperture.Design.from_toml(GOOD)
    with pytest.raises(ValueError, match=r"optics\.f_number"):
        d.with_(pixel_pitch_um=2.0)


def test_bad_design_lists_every_problem_with_suggestion():
    text = GOOD.replace("focal_length_mm", "focal_lenght_mm").replace("f_number = 2", "f_number = -2").replace('"circle"', '"circl"')
    with pytest.raises(ValueError) as e:
        aperture.Design.from_toml(text)
    msg = str(e.value)
    assert "3 problem(s)" in msg
    assert "did you mean `focal_length_mm`?" in msg
    assert "optics.f_number: -2 is out of range: 0.5 to 10000 (N ≥ 0.5" in msg
    assert "pupil.shape" in msg and "circl" in msg


def test_message_is_the_one_aperture_validate_prints(tmp_path):
    exe = REPO / "target" / "release" / "aperture"
    assert exe.is_file(), "build the CLI first (cargo build --release): the test compares with it"
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD.replace("f_number = 2", "f_number = 0.1").replace("focal_length_mm", "focal_lenght_mm"))
    out = subprocess.run([exe, "validate", bad], capture_output=True, text=True)
    assert out.returncode != 0
    with pytest.raises(ValueError) as e:
        aperture.Design.from_toml(bad)
    # the CLI prints "error: " + the same text
    assert str(e.value) in out.stderr, (str(e.value), out.stderr)


def test_undersampled_phase_is_refused_at_load():
    text = GOOD + '[[pupil.phase]]\nkind = "defocus"\nw20_waves = 40\n[sampling]\npupil_samples = 64\n'
    with pytest.raises(ValueError, match="pupil_samples >= "):
        aperture.Design.from_toml(text)


def test_missing_file_is_a_value_error():
    with pytest.raises(ValueError, match="no such design file"):
        aperture.Design.from_toml("no_such_design.toml")


def test_with_an_indexed_key_changes_one_phase_term():
    d = aperture.Design.from_toml(EXAMPLES / "cubic_f2.toml")
    strong = d.with_(**{"pupil.phase[0].alpha_waves": 10.0})
    assert strong.to_dict()["pupil"]["phase"][0]["alpha_waves"] == 10.0
    with pytest.raises(ValueError, match="has 1 element"):
        d.with_(**{"pupil.phase[2].alpha_waves": 1.0})
