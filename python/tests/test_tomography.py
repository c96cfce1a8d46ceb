"""Tomography against scikit-image on the same images and sinograms."""

from __future__ import annotations

import numpy as np
import pytest

import aperture
from conftest import peer


def phantom():
    """scikit-image's Shepp-Logan phantom rescaled by 0.4 to 160² (its Radon gallery example)."""
    skimage_data = peer("skimage.data")
    transform = peer("skimage.transform")
    return transform.rescale(skimage_data.shepp_logan_phantom(), 0.4, mode="reflect", channel_axis=None)


def test_radon_matches_scikit_image():
    transform = peer("skimage.transform")
    img = phantom()
    theta = np.linspace(0.0, 180.0, 160, endpoint=False)
    ours = aperture.tomography.radon(img, theta)
    theirs = transform.radon(img, theta=theta)
    assert ours.shape == theirs.shape == (160, 160)
    assert np.max(np.abs(ours - theirs)) < 1e-9 * theirs.max()
    # a non-square image: scikit-image crops it to its central square
    rect = np.zeros((40, 50))
    rect[15:25, 20:30] = 1.0
    assert np.allclose(aperture.tomography.radon(rect, [0.0, 30.0]), transform.radon(rect, theta=[0.0, 30.0]), atol=1e-12)


@pytest.mark.parametrize("name", ["ramp", "shepp-logan", "cosine", "hamming", "hann"])
def test_iradon_matches_scikit_image(name):
    transform = peer("skimage.transform")
    img = phantom()
    theta = np.linspace(0.0, 180.0, 160, endpoint=False)
    sino = transform.radon(img, theta=theta)
    ours = aperture.tomography.iradon(sino, theta, filter_name=name)
    theirs = transform.iradon(sino, theta=theta, filter_name=name)
    assert np.max(np.abs(ours - theirs)) < 1e-10


def test_reconstruct_sart_and_cgls_against_scikit_image():
    transform = peer("skimage.transform")
    img = phantom()
    theta = np.linspace(0.0, 180.0, 160, endpoint=False)
    sino = transform.radon(img, theta=theta)
    ours = aperture.tomography.reconstruct(sino, theta, "sart", iterations=2, truth=img)
    first = transform.iradon_sart(sino, theta=theta)
    theirs = transform.iradon_sart(sino, theta=theta, image=first.copy())
    assert np.max(np.abs(ours.image - theirs)) < 1e-10
    rms = np.sqrt(np.mean((theirs - img) ** 2))
    assert ours.rms_error == pytest.approx(rms, abs=1e-12)
    assert ours.psnr_db == pytest.approx(20 * np.log10(1 / rms), abs=1e-9)
    fbp = aperture.tomography.reconstruct(sino, theta, "fbp", truth=img)
    cgls = aperture.tomography.reconstruct(sino, method="cgls", truth=img)
    assert cgls.iterations == 20 and cgls.psnr_db >= fbp.psnr_db


def test_bad_input_names_the_argument():
    sino = np.zeros((32, 10))
    with pytest.raises(ValueError, match="angles"):
        aperture.tomography.iradon(sino, np.arange(9.0))
    with pytest.raises(ValueError, match="filter_name"):
        aperture.tomography.iradon(sino, filter_name="parzen")
    with pytest.raises(ValueError, match="method"):
        aperture.tomography.reconstruct(sino, method="art")
    bad = sino.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match="sinogram"):
        aperture.tomography.reconstruct(bad)
