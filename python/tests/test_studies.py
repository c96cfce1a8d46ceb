"""The studies from Python give the CLI's numbers."""

from __future__ import annotations

import json

import numpy as np
import pytest

import aperture
from conftest import EXAMPLES, REPO, close_to_golden


def test_multiaperture_analyze_equals_the_golden_cli_summary():
    a = aperture.multiaperture.analyze(aperture.Design.from_toml(EXAMPLES / "tombo_analysis_a.toml"))
    golden = json.loads((REPO / "tests" / "golden" / "multiaperture_analyze_a.json").read_text())
    close_to_golden(a.to_dict(), golden)
    assert a.array_aliasing_limit == golden["array_aliasing_limit"]
    u = a.stf["u_cutoff"]
    assert u[0] == 0 and np.all(np.diff(u) > 0)
    assert a.stf["stf_array"][0] == pytest.approx(1.0) and a.stf["stf_single"][0] == pytest.approx(1.0)
    assert set(a.mse) >= {"mse_array", "mse_single", "excess_noise_factor"}


def test_simulate_equals_the_golden_cli_summary(camera):
    design = aperture.Design.from_toml(EXAMPLES / "tombo.toml")
    cap = aperture.multiaperture.simulate(design, camera)
    golden = json.loads((REPO / "tests" / "golden" / "tombo_simulate_camera.json").read_text())
    got = cap.to_dict()
    shared = {k: got[k] for k in golden if k in got}
    missing = set(golden) - set(got)
    # what the command line adds beside the library's summary: its input file, the crop it
    # made of the image it read, the format of the files it wrote and their clamping
    assert missing == {"design", "scene_crop", "frame_format", "samples_clamped_to_0_1"}, missing
    close_to_golden(shared, {k: golden[k] for k in shared})


def test_simulate_then_superres_beats_bicubic(camera):
    design = aperture.Design.from_toml(EXAMPLES / "tombo.toml")
    cap = aperture.multiaperture.simulate(design, camera, seed=3)
    again = aperture.multiaperture.simulate(design, camera, seed=3)
    np.testing.assert_array_equal(cap.frames, again.frames)  # deterministic for a seed
    k, r = cap.frames.shape[0], cap.scale
    assert cap.shifts.shape == (k, 2) and cap.truth.shape == (cap.frames.shape[1] * r, cap.frames.shape[2] * r)
    known = aperture.superres(cap.frames, r, shifts=cap.shifts, cutoff=cap.optical_cutoff_cyc_per_lowres_px,
                              fill_factor=cap.fill_factor, truth=cap.truth)
    assert known.image.shape == cap.truth.shape
    assert known.gain_over_bicubic_db > 3.0, known.to_dict()
    # registered shifts: the same sign convention as the capture's
    reg = aperture.superres(cap.frames, r, cutoff=cap.optical_cutoff_cyc_per_lowres_px,
                            fill_factor=cap.fill_factor, truth=cap.truth)
    rel = cap.shifts - cap.shifts[0]
    assert np.abs(reg.shifts - rel).max() < 0.05, (reg.shifts, rel)
    assert reg.lambda_ > 0 and reg.noise_sigma > 0
    assert abs(reg.psnr_db - known.psnr_db) < 0.5


def test_simulate_with_an_all_sky_depth_map_equals_no_depth(camera):
    design = aperture.Design.from_toml(EXAMPLES / "tombo.toml")
    flat = aperture.multiaperture.simulate(design, camera, seed=2)
    sky = aperture.multiaperture.simulate(design, camera, depth=np.full(camera.shape, np.inf), seed=2)
    np.testing.assert_allclose(sky.frames, flat.frames, atol=1e-12)
    with pytest.raises(ValueError, match="depth"):
        aperture.multiaperture.simulate(design, camera, depth=-np.ones(camera.shape))


def test_edof_study_equals_the_golden_cli_summary():
    # examples/edof.toml names its scene (the camera image, 256² centre crop): the same run
    # as the CLI golden test, so every number must agree
    s = aperture.edof.study(aperture.Design.from_toml(EXAMPLES / "edof.toml"))
    golden = json.loads((REPO / "tests" / "golden" / "edof_camera.json").read_text())
    got = s.to_dict()
    # the scene's path is written as the caller spelt it
    got["scene"].pop("source"), golden["scene"].pop("source")
    close_to_golden(got, golden)
    worst = {d["kind"]: d["worst_psnr_db"] for d in s.designs}
    # the premise of EDOF: over the range the searched cubic mask beats the clear lens
    assert worst["cubic"] > worst["clear"] + 3


def test_report_writes_the_page_and_returns_report_json(tmp_path, clear_f2):
    small = clear_f2.with_(sampling={"pupil_samples": 64})
    r = aperture.report([small], tmp_path / "out")
    html = (tmp_path / "out" / "index.html").read_text()
    assert "<html" in html and "clear_f2" in html
    on_disk = json.loads((tmp_path / "out" / "report.json").read_text())
    assert on_disk == r.to_dict()


def test_edof_study_in_f32_is_within_a_hundredth_of_a_db_of_f64():
    # a small study (64² crop, one regime, few search steps): f32 transforms move each
    # restored PSNR by well under 0.01 dB (docs/design-file.md, [sampling] precision)
    d = aperture.Design.from_toml(EXAMPLES / "edof.toml").with_(
        **{
            "edof.scene_size": 64,
            "edof.optimise_steps": 3,
            "edof.designs": ["clear", "cubic"],
            "edof.regimes_full_well_e": [1000],
            "edof.regimes_read_noise_e": [3],
        }
    )
    f64 = aperture.edof.study(d)
    f32 = aperture.edof.study(d, precision="f32")
    a = {x["kind"]: x["worst_psnr_db"] for x in f64.designs}
    b = {x["kind"]: x["worst_psnr_db"] for x in f32.designs}
    assert a.keys() == b.keys() == {"clear", "cubic"}
    for k in a:
        assert abs(a[k] - b[k]) < 0.01, (k, a[k], b[k])
    with pytest.raises(ValueError, match="precision"):
        aperture.edof.study(d, precision="f16")


def test_edof_study_with_an_empty_regimes_list_skips_the_sweep_only():
    # docs/design-file.md: an empty regimes list skips the noise-regime sweep;
    # every nominal number stays the one of the study with the sweep
    small = {
        "edof.scene_size": 64,
        "edof.optimise_steps": 3,
        "edof.designs": ["clear", "stopped_optimal"],
        "edof.regimes_read_noise_e": [3],
    }
    base = aperture.Design.from_toml(EXAMPLES / "edof.toml")
    swept = aperture.edof.study(base.with_(**small, **{"edof.regimes_full_well_e": [1000]}))
    nominal = aperture.edof.study(base.with_(**small, **{"edof.regimes_full_well_e": []}))
    assert len(swept.regime_map) == 1 and nominal.regime_map == []
    assert swept.designs == nominal.designs
    assert swept.gain_db == nominal.gain_db
