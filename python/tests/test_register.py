"""Registration against scikit-image's phase_cross_correlation."""

from __future__ import annotations

import numpy as np
import pytest

import aperture
from conftest import peer


def fourier_shift(image, dy, dx):
    """image(y − dy, x − dx): the content moved by (+dy, +dx), circularly."""
    fy = np.fft.fftfreq(image.shape[0])[:, None]
    fx = np.fft.fftfreq(image.shape[1])[None, :]
    return np.fft.ifft2(np.fft.fft2(image) * np.exp(-2j * np.pi * (fy * dy + fx * dx))).real


@pytest.mark.parametrize("dy,dx", [(3.3, -7.6), (-12.25, 0.4), (0.07, 5.93)])
def test_register_agrees_with_scikit_image(camera, dy, dx):
    registration = peer("skimage.registration")
    ref = camera[64:320, 96:352]
    moved = fourier_shift(ref, dy, dx)
    ours = np.array(aperture.register(ref, moved))
    theirs, _, _ = registration.phase_cross_correlation(ref, moved, upsample_factor=100)
    assert np.abs(ours - theirs).max() <= 0.01 + 1e-9
    assert np.abs(ours - (-dy, -dx)).max() <= 0.015  # the sign: moved by +a → −a


def test_register_on_natural_image_crops(camera):
    # an aperiodic pair: two overlapping crops of one image, 4 px down, 9 px right
    ref = camera[100:356, 100:356]
    moved = camera[96:352, 91:347]  # content moved by (+4, +9)
    dy, dx = aperture.register(ref, moved)
    assert (dy, dx) == pytest.approx((-4, -9), abs=0.05)


def test_featureless_frame_warns():
    flat = np.full((64, 64), 0.5)
    ref = np.random.default_rng(1).random((64, 64))
    with pytest.warns(RuntimeWarning, match="unreliable"):
        aperture.register(ref, flat)
