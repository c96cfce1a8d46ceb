"""aperture.lens against optiland 0.6.3 on the Cooke triplet (its sample
``CookeTriplet`` is the prescription of examples/cooke_triplet.toml), and
the lens-scale law against third-order theory."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import aperture
from conftest import EXAMPLES, peer

COOKE = EXAMPLES / "cooke_triplet.toml"


@pytest.fixture(scope="module")
def optiland_cooke():
    peer("optiland")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from optiland.samples.objectives import CookeTriplet

        return CookeTriplet()


@pytest.fixture(scope="module")
def traced():
    return aperture.lens.trace(COOKE, sampling="hexapolar", rays=12)


def test_first_order_matches_optiland(traced, optiland_cooke):
    p = optiland_cooke.paraxial
    assert traced.efl_mm == pytest.approx(float(p.f2()), rel=1e-9)
    assert traced.f_number == pytest.approx(float(p.FNO()), rel=1e-9)
    assert traced.entrance_pupil["position_mm"] == pytest.approx(float(p.EPL()), rel=1e-9)
    # optiland gives the exit pupil from the image plane, aperture from the last vertex
    xp_from_image = traced.exit_pupil["position_mm"] - traced.image_distance_mm
    assert xp_from_image == pytest.approx(float(p.XPL()), rel=1e-9)


def test_on_axis_hexapolar_spots_match_optiland(traced, optiland_cooke):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from optiland.analysis import SpotDiagram

        rms_mm = SpotDiagram(optiland_cooke, num_rings=6, distribution="hexapolar").rms_spot_radius()
    ours = [s for s in traced.spots if s["field_deg"] == 0.0]
    assert [s["wavelength_nm"] for s in ours] == [480.0, 550.0, 650.0]
    for s, theirs in zip(ours, rms_mm[0]):
        assert s["rays"] == 127
        assert s["rms_chief_um"] == pytest.approx(float(theirs) * 1e3, rel=1e-6)


def test_off_axis_chief_ray_is_stop_aimed(traced, optiland_cooke):
    """optiland launches the chief ray at the paraxial pupil centre; aperture
    aims it at the stop centre. optiland's chief ray is then one of
    aperture's rays (the pupil point shifted back by the aim offset), so it
    lands inside aperture's spot, apart from its chief ray (measured at
    550 nm: 0.30 µm at 14°, 2.5 µm at 20°), not on it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from optiland.analysis import SpotDiagram

        data = SpotDiagram(optiland_cooke, num_rings=6, distribution="hexapolar").data
    for k, field in ((1, 14.0), (2, 20.0)):
        ours = next(s for s in traced.spots if s["field_deg"] == field and s["wavelength_nm"] == 550.0)
        theirs = float(np.asarray(data[k][1].y)[0])
        gap_um = abs(ours["chief_height_mm"] - theirs) * 1e3
        assert 1e-3 < gap_um < ours["geo_chief_um"], (field, gap_um)


def test_arrays_and_seidel():
    r = aperture.lens.trace(COOKE, opd_samples=64)
    assert r.opd_waves.shape == (64, 64) and r.opd_waves.dtype == np.float64
    assert np.isfinite(r.opd_waves).all() and np.isfinite(r.psf).all()
    assert r.psf.sum() == pytest.approx(1.0, abs=1e-6)
    assert r.mtf["mtf_radial"][0] == pytest.approx(1.0)
    s = r.seidel
    for key, want in zip(("S1", "S2", "S3", "S4", "S5"), (0.00696, -0.00123, -0.00891, 0.02572, -0.00186)):
        assert s[key] == pytest.approx(want, abs=2e-5)
    assert r.wavefront_waves["W040"] == pytest.approx(s["S1"] / (8 * 550e-6), rel=1e-9)


def test_lens_scale_exponent_is_one_quarter():
    s = aperture.lens.scale(EXAMPLES / "singlet_lac9.toml", [1, 4, 16, 64], [4, 6, 8, 12, 16, 24, 32])
    assert len(s.rows) == 28
    assert s.exponent == pytest.approx(0.25, abs=0.03)
    assert s.lohmann_exponent == pytest.approx(1 / 3)


def test_bad_lens_is_a_value_error():
    text = COOKE.read_text().replace('"F2"', '"F3"')
    with pytest.raises(ValueError, match="unknown glass"):
        aperture.lens.trace(text)
    with pytest.raises(ValueError, match="sampling"):
        aperture.lens.trace(COOKE, sampling="random")


def test_lens_psf_is_the_polychromatic_psf_on_the_paraxial_grid():
    t = aperture.lens.trace(COOKE, rays=16)
    p = aperture.lens.psf(COOKE, field_deg=0.0, opd_samples=96)
    assert p.data.sum() == pytest.approx(1.0, abs=1e-9)
    assert p.data.shape[0] == p.data.shape[1]
    # a polychromatic PSF is sampled for its shortest wavelength: λ_min·N/Q, Q = 2
    assert p.sample_um == pytest.approx(0.480 * t.f_number / 2, rel=1e-9)
    assert p.wavelength_nm == pytest.approx(550.0)
    assert 0.0 < p.strehl < 1.0
    # on axis the lens is rotationally symmetric: so is its PSF (about the peak sample)
    m = p.data.shape[0]
    core = p.data[1:, 1:] if m % 2 == 0 else p.data
    assert np.abs(core - core[:, ::-1]).max() < 1e-6 * core.max()
    assert np.abs(core - core[::-1, :]).max() < 1e-6 * core.max()


def test_lens_psf_states_the_off_axis_stretch():
    # on axis no stretch; at 20° the oblique bundle widens the pattern about
    # 1/cos θ' sagittally and 1/cos³ θ' tangentially (docs/design-file.md)
    assert aperture.lens.psf(COOKE, field_deg=0.0, opd_samples=96).image_stretch == (1.0, 1.0)
    sx, sy = aperture.lens.psf(COOKE, field_deg=20.0).image_stretch
    assert 1.0 < sx < 1.1 and 1.12 < sy < 1.3 and sy > sx
    tf = aperture.lens.through_focus(COOKE, w20_waves=[0.0], field_deg=20.0)
    assert tf.image_stretch == pytest.approx((sx, sy), rel=1e-9)
    # a pupil design is paraxial: nothing to state
    d = aperture.Design.from_toml((EXAMPLES / "clear_f2.toml").read_text())
    assert aperture.psf(d).image_stretch is None


def test_lens_through_focus_polychromatic_and_monochromatic():
    dz = np.arange(-200.0, 101.0, 10.0)
    mono = aperture.lens.through_focus(COOKE, dz_um=dz, field_deg=0.0, opd_samples=96, monochromatic=True)
    poly = aperture.lens.through_focus(COOKE, dz_um=dz, field_deg=0.0, opd_samples=96)
    np.testing.assert_allclose(mono.dz_um, dz, atol=1e-9)
    # the primary wavelength focuses about 60 µm inside the prescription's image plane
    assert mono.dz_um[mono.strehl.argmax()] == pytest.approx(-60.0, abs=10.0)
    # longitudinal colour: the polychromatic peak Strehl is lower
    assert poly.strehl.max() < mono.strehl.max()
    assert np.allclose(poly.stack.sum(axis=(1, 2)), 1.0, atol=1e-6)
    with pytest.raises(ValueError, match="w20_waves / dz_um"):
        aperture.lens.through_focus(COOKE, w20_waves=[0.0], dz_um=[0.0])


def test_lens_edof_carries_the_traced_wavefront():
    text = COOKE.read_text(encoding="utf-8") + """
[edof]
distances = 5
designs = ["clear", "stopped"]
regimes_full_well_e = [20000]
regimes_read_noise_e = [3]
"""
    star = np.zeros((64, 64))
    yy, xx = np.mgrid[-32:32, -32:32]
    star[np.sin(16 * np.arctan2(yy, xx)) > 0] = 1.0
    s = aperture.lens.edof(text, scene=star)
    assert s.lens["traced"]["prescription"] == "cooke_triplet"
    assert s.lens["f_number"] == pytest.approx(traced_f_number(), rel=1e-9)
    clear, stopped = s.designs
    # the minimum-RMS focus is no worse than the prescription's image plane
    at_plane = aperture.lens.trace(COOKE).opd["rms_waves"]
    assert clear["lens_wavefront"]["rms_waves"] <= at_plane + 1e-9
    # closing the stop shrinks the aberrations
    assert stopped["lens_wavefront"]["rms_waves"] < 0.2 * clear["lens_wavefront"]["rms_waves"]
    assert stopped["f_number"] > clear["f_number"]
    with pytest.raises(ValueError, match="designs"):
        aperture.lens.edof(text.replace('"stopped"]', '"design"]'), scene=star)


def traced_f_number():
    return aperture.lens.trace(COOKE).f_number


def test_opd_sampling_is_chosen_when_not_given_and_checked_when_given():
    singlet = EXAMPLES / "singlet_lac9.toml"
    # 128 samples do not resolve the singlet's wavefront at its paraxial focus
    with pytest.raises(ValueError, match="use opd_samples >= "):
        aperture.lens.psf(singlet, opd_samples=128)
    with pytest.raises(ValueError, match="opd_samples"):
        aperture.lens.psf(singlet, opd_samples=-1)
    r = aperture.lens.trace(singlet, rays=16)
    n = r.opd["samples"]
    assert n > 128 and n % 8 == 0
    chosen = aperture.lens.psf(singlet)
    given = aperture.lens.psf(singlet, opd_samples=n)
    np.testing.assert_array_equal(chosen.data, given.data)


def test_a_lens_far_from_focus_has_rays_but_no_psf():
    # the singlet's image plane 32.74 mm towards the lens: ~205 waves RMS of
    # defocus, beyond what 2048 OPD samples resolve
    text = (EXAMPLES / "singlet_lac9.toml").read_text()
    assert "thickness_mm = 92.7383463" in text
    far = aperture.lens.trace(text.replace("thickness_mm = 92.7383463", "thickness_mm = 60"), rays=32)
    near = aperture.lens.trace(EXAMPLES / "singlet_lac9.toml", rays=32)
    assert far.psf is None and far.mtf is None
    assert far.opd["psf_strehl"] is None and far.opd["samples"] == 128
    assert far.opd_waves.shape == (128, 128)
    assert any("no PSF or MTF" in w for w in far.warnings)
    moved = far.spots[0]["best_focus_shift_mm"] - near.spots[0]["best_focus_shift_mm"]
    assert moved == pytest.approx(32.7383463, abs=1e-5)
    assert near.psf is not None and near.opd["psf_strehl"] > 0
