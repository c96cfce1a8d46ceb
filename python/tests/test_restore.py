"""Restoration against scikit-image on the same periodic problem."""

from __future__ import annotations

import numpy as np
import pytest

import aperture
from conftest import peer


def gaussian_psf(size=15, sigma=1.6):
    r = np.arange(size) - size // 2
    g = np.exp(-(r[:, None] ** 2 + r[None, :] ** 2) / (2 * sigma**2))
    return g / g.sum()


def padded_scene(camera, margin=48):
    """The camera image inside a black margin wider than three PSF radii: zero-padded
    ('same') and circular convolutions then agree, so scikit-image's and our RL iterate
    the same problem."""
    scene = np.zeros((256 + 2 * margin, 256 + 2 * margin))
    scene[margin:-margin, margin:-margin] = camera[128:384, 128:384]
    return scene


def test_convolve_is_circular_and_keeps_flux(camera):
    psf = gaussian_psf()
    b = aperture.convolve(camera, psf)
    assert b.sum() == pytest.approx(camera.sum(), rel=1e-12)
    shifted = aperture.convolve(np.roll(camera, (5, -3), axis=(0, 1)), psf)
    np.testing.assert_allclose(shifted, np.roll(b, (5, -3), axis=(0, 1)), atol=1e-12)


def test_richardson_lucy_matches_scikit_image(camera):
    restoration = peer("skimage.restoration")
    psf = gaussian_psf()
    scene = padded_scene(camera)
    blurred = aperture.convolve(scene, psf)
    ours = aperture.richardson_lucy(blurred, psf, num_iter=30)
    theirs = restoration.richardson_lucy(blurred, psf, num_iter=30, clip=False)
    assert np.abs(ours - theirs).max() < 1e-6 * scene.max()
    assert np.abs(ours - scene).mean() < np.abs(blurred - scene).mean()


def test_flat_wiener_matches_scikit_image_with_an_impulse_regulariser(camera):
    restoration = peer("skimage.restoration")
    psf = gaussian_psf()
    blurred = aperture.convolve(camera, psf)
    ours = aperture.wiener(blurred, psf, 1e-3, prior="flat")
    # skimage's filter H*/(|H|² + balance·|R|²) with R the unit impulse is the flat filter
    impulse = np.zeros_like(camera)
    impulse[0, 0] = 1
    big_psf = np.zeros_like(camera)
    c = camera.shape[0] // 2
    big_psf[c - 7 : c + 8, c - 7 : c + 8] = psf
    theirs = restoration.wiener(blurred, big_psf, 1e-3, reg=impulse, clip=False)
    # one difference by design: ours passes zero frequency unchanged (W(0) = 1, the mean is
    # kept), skimage's scales it by 1/(1 + K); every other frequency is the same filter
    k = 1e-3
    dc = blurred.mean() * k / (1 + k)
    assert np.abs(ours - theirs - dc).max() < 1e-9


def test_spectrum_prior_wiener_beats_the_blur_under_noise(camera):
    psf = gaussian_psf()
    rng = np.random.default_rng(7)
    sigma = 0.01
    noisy = aperture.convolve(camera, psf) + rng.normal(0, sigma, camera.shape)
    err = lambda x: np.sqrt(np.mean((x - camera) ** 2))
    restored = aperture.wiener(noisy, psf)  # prior fitted, σ estimated
    told = aperture.wiener(noisy, psf, noise_sigma=sigma)
    assert err(restored) < 0.8 * err(noisy)
    assert err(told) < 0.8 * err(noisy)
    # under-regularised (balance ≪ 1) amplifies the noise
    assert err(aperture.wiener(noisy, psf, balance=1e-4, noise_sigma=sigma)) > err(told)


def test_tv_restores_a_piecewise_constant_scene():
    scene = np.zeros((128, 128))
    scene[32:96, 32:96] = 0.8
    scene[50:70, 10:120] = 0.3
    psf = gaussian_psf(size=11, sigma=1.5)
    rng = np.random.default_rng(3)
    noisy = aperture.convolve(scene, psf) + rng.normal(0, 0.01, scene.shape)
    restored = aperture.tv_deconvolve(noisy, psf, weight=0.01)
    err = lambda x: np.sqrt(np.mean((x - scene) ** 2))
    assert err(restored) < 0.6 * err(noisy)


def test_inputs_are_not_modified_and_other_dtypes_are_accepted(camera):
    img32 = (camera * 255).astype(np.uint8)
    before = img32.copy()
    psf = gaussian_psf().astype(np.float32)
    out = aperture.richardson_lucy(img32, psf, num_iter=3)
    assert out.dtype == np.float64 and out.shape == img32.shape
    np.testing.assert_array_equal(img32, before)
    np.testing.assert_allclose(out, aperture.richardson_lucy(img32.astype(np.float64), psf.astype(np.float64), num_iter=3), rtol=1e-6)


def test_f32_precision_restores_within_001_db_and_bad_values_are_named(camera):
    # the f32 transform path of convolve, wiener, richardson_lucy and tv_deconvolve: float64
    # images in and out, PSNR within 0.01 dB of f64 (Rust: precision_restore_f32.rs)
    psf = gaussian_psf()
    b64 = aperture.convolve(camera, psf)
    b32 = aperture.convolve(camera, psf, precision="f32")
    assert b32.dtype == np.float64
    assert 1e-12 < np.abs(b32 - b64).max() / b64.max() < 1e-6

    def psnr(x):
        return 10 * np.log10(1.0 / np.mean((x - camera) ** 2))

    for call in (
        lambda p: aperture.wiener(b64, psf, 1e-3, prior="flat", precision=p),
        lambda p: aperture.wiener(b64, psf, noise_sigma=1e-3, precision=p),
        lambda p: aperture.richardson_lucy(b64, psf, num_iter=10, precision=p),
        lambda p: aperture.tv_deconvolve(b64, psf, 1e-3, num_iter=20, precision=p),
    ):
        r64, r32 = call("f64"), call("f32")
        assert r32.dtype == np.float64
        assert np.abs(r32 - r64).max() > 1e-12  # the f32 path was really taken
        assert abs(psnr(r32) - psnr(r64)) < 0.01
    with pytest.raises(ValueError, match="precision"):
        aperture.wiener(b64, psf, 1e-3, prior="flat", precision="f16")
