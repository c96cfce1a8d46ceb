"""PSF, MTF, through focus and depth of field against closed forms and prysm."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aperture
from conftest import EXAMPLES, peer


def test_acceptance_line(clear_f2):
    # the README's line: the clear f/2 lens at focus has Strehl 1
    assert aperture.psf(clear_f2).strehl == 1.0


def test_psf_sampling_and_normalisation(clear_f2):
    p = aperture.psf(clear_f2)
    assert p.data.dtype == np.float64 and p.data.shape == (512, 512)
    assert p.data.sum() == pytest.approx(1.0, abs=1e-12)
    assert p.sample_um == pytest.approx(0.55 * 2 / 2, rel=1e-12)  # λN/Q
    assert np.unravel_index(p.data.argmax(), p.data.shape) == (256, 256)
    # defocus lowers the Strehl ratio as exp(-(2π σ_W)²) for small W20, σ_W = W20/√12
    w = 0.05
    s = aperture.psf(clear_f2, w20_waves=w).strehl
    assert s == pytest.approx(math.exp(-((2 * math.pi * w / math.sqrt(12)) ** 2)), rel=2e-3)


def _prysm_pupil(design_samples):
    """Our pupil grid (pixel-centred, symmetric: x_j = (j − (n−1)/2)·2/n, radius 1)."""
    n = design_samples
    v = (np.arange(n) - (n - 1) / 2) * (2.0 / n)
    x, y = np.meshgrid(v, v)
    return np.hypot(x, y)


def test_psf_and_mtf_match_prysm(clear_f2):
    prysm = peer("prysm")
    from prysm.geometry import circle
    from prysm.otf import mtf_from_psf
    from prysm.propagation import Wavefront

    d = clear_f2.with_(sampling={"pupil_samples": 128})
    ours = aperture.psf(d)
    diameter_mm = 50 / 2
    n = 128
    rr = _prysm_pupil(n) * diameter_mm / 2
    dx_mm = diameter_mm / n
    wf = Wavefront.from_amp_and_phase(circle(diameter_mm / 2, rr).astype(float), None, 0.55, dx_mm)
    theirs = wf.focus(50.0, Q=2).intensity
    data = theirs.data / theirs.data.sum()
    assert theirs.dx == pytest.approx(ours.sample_um, rel=1e-9)
    assert data.shape == ours.data.shape
    assert np.abs(data - ours.data).max() <= 1e-6 * ours.data.max()
    m_ours = aperture.mtf(d)
    m_theirs = mtf_from_psf(theirs)
    assert m_theirs.dx == pytest.approx(m_ours.sample_cyc_per_mm, rel=1e-9)
    assert np.abs(m_theirs.data - m_ours.data).max() <= 1e-6


def test_mtf_of_a_clear_circle_is_the_analytic_one(clear_f2):
    m = aperture.mtf(clear_f2)
    assert m.cutoff_cyc_per_mm == pytest.approx(1 / (0.55e-3 * 2), rel=1e-12)
    nu = m.freq_norm[(m.freq_norm > 0.05) & (m.freq_norm < 0.95)]
    got = m.x[(m.freq_norm > 0.05) & (m.freq_norm < 0.95)]
    exact = 2 / np.pi * (np.arccos(nu) - nu * np.sqrt(1 - nu**2))  # Goodman eq. 6-33
    assert np.abs(got - exact).max() < 5e-3  # 256-sample pupil: the disc's staircase edge
    assert np.all(m.x[m.freq_norm > 1.0 + 2 / 256] < 1e-12)  # zero beyond the cutoff


def test_through_focus_is_symmetric_and_peaks_at_focus(clear_f2):
    w = np.linspace(-1, 1, 9)
    tf = aperture.through_focus(clear_f2.with_(sampling={"pupil_samples": 128}), w20_waves=w)
    assert tf.stack.shape == (9, 256, 256)
    np.testing.assert_allclose(tf.stack.sum(axis=(1, 2)), 1.0, atol=1e-12)
    assert tf.w20_waves[tf.strehl.argmax()] == 0.0
    np.testing.assert_allclose(tf.strehl, tf.strehl[::-1], rtol=1e-9)  # |PSF| is even in W20
    assert tf.dz_um == pytest.approx(8 * 2**2 * 0.55 * w)  # Δz = 8N²λ·W20
    one = aperture.psf(clear_f2.with_(sampling={"pupil_samples": 128}), w20_waves=0.5)
    np.testing.assert_allclose(tf.stack[6], one.data, atol=1e-15)
    # planes by image-plane shift
    tz = aperture.through_focus(clear_f2.with_(sampling={"pupil_samples": 128}), dz_um=[0.0, 17.6])
    assert tz.w20_waves == pytest.approx([0.0, 1.0])


def test_dof_matches_the_formulas():
    f, n, c = 50.0, 2.8, 30.0
    r = aperture.dof(f, n, c, focus_m=5.0)
    h = (f * 1e-3) ** 2 / (n * c * 1e-6) + f * 1e-3
    assert r["hyperfocal_m"] == pytest.approx(h, rel=1e-12)
    s, F = 5.0, f * 1e-3
    assert r["near_m"] == pytest.approx(s * (h - F) / (h + s - 2 * F), rel=1e-12)
    assert r["far_m"] == pytest.approx(s * (h - F) / (h - s), rel=1e-12)
    assert r["depth_of_focus_um"] == pytest.approx(2 * n * c, rel=1e-12)
    at_h = aperture.dof(f, n, c)
    assert at_h["far_m"] is None and at_h["near_m"] == pytest.approx(h / 2, rel=1e-3)
    with pytest.raises(ValueError, match="f_number"):
        aperture.dof(f, -1, c)
    with pytest.raises(ValueError, match="focus_m"):
        aperture.dof(f, n, c, focus_m=0.01)


def test_f32_precision_matches_f64_and_bad_values_are_named(clear_f2):
    # issue 16 §2: the f32 FFT path is within 1e-6 of the f64 peak and keeps
    # float64 outputs and f64 sums; the keyword overrides [sampling] precision
    d = clear_f2.with_(sampling={"pupil_samples": 128})
    p64 = aperture.psf(d, w20_waves=0.3)  # defocused: the general complex path
    p32 = aperture.psf(d, w20_waves=0.3, precision="f32")
    assert p32.data.dtype == np.float64
    diff = np.abs(p32.data - p64.data).max() / p64.data.max()
    assert 1e-12 < diff < 1e-6  # the f32 path was really taken
    assert p32.strehl == pytest.approx(p64.strehl, abs=1e-5)
    assert p32.data.sum() == pytest.approx(1.0, abs=1e-6)
    tf = aperture.through_focus(d, w20_waves=[0.0, 0.3], precision="f32")
    np.testing.assert_allclose(tf.stack[1], p32.data, atol=1e-15)
    from_file = aperture.psf(d.with_(sampling={"precision": "f32"}), w20_waves=0.3)
    np.testing.assert_array_equal(from_file.data, p32.data)
    with pytest.raises(ValueError, match="precision"):
        aperture.psf(d, precision="f16")
