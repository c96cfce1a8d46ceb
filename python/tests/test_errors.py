"""Errors a Python user meets: ValueError for bad input, never a panic."""

from __future__ import annotations

import numpy as np
import pytest

import aperture


def test_mutated_design_nan_array_and_wrong_shape_raise_value_error(clear_f2):
    with pytest.raises(ValueError, match="f_number"):
        clear_f2.with_(f_number=float("nan"))
    image = np.ones((32, 32))
    image[3, 4] = np.nan
    with pytest.raises(ValueError, match=r"(?i)image = nan"):
        aperture.richardson_lucy(image, np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"shape \[4, 32, 32\]"):
        aperture.wiener(np.ones((4, 32, 32)), np.ones((3, 3)), 1e-3, prior="flat")
    with pytest.raises(ValueError, match="must have the reference's shape"):
        aperture.register(np.ones((32, 32)), np.ones((32, 16)))
    with pytest.raises(ValueError, match="larger than the image"):
        aperture.convolve(np.ones((8, 8)), np.ones((9, 9)))


def test_keyword_values_are_checked(clear_f2):
    with pytest.raises(ValueError, match="w20_waves"):
        aperture.psf(clear_f2, w20_waves=float("inf"))
    with pytest.raises(ValueError, match="prior"):
        aperture.wiener(np.ones((16, 16)), np.ones((3, 3)), prior="laplace")
    with pytest.raises(ValueError, match="balance"):
        aperture.wiener(np.ones((16, 16)), np.ones((3, 3)), prior="flat")
    with pytest.raises(ValueError, match="boundary"):
        aperture.richardson_lucy(np.ones((16, 16)), np.ones((3, 3)), boundary="wrap")
    with pytest.raises(ValueError, match="scale"):
        aperture.superres(np.ones((4, 16, 16)), 40)
    with pytest.raises(ValueError, match="method"):
        aperture.superres(np.ones((4, 16, 16)), 2, method="magic")
    with pytest.raises(ValueError, match="w20_waves / dz_um"):
        aperture.through_focus(clear_f2)


def test_memory_limit_is_a_runtime_error(clear_f2):
    with pytest.raises(RuntimeError, match="GB"):
        aperture.psf(clear_f2, max_memory_gb=1e-6)


def test_no_panic_exception_on_odd_inputs(clear_f2):
    odd = [
        lambda: aperture.richardson_lucy(np.ones((1, 1)), np.ones((1, 1)), num_iter=0),
        lambda: aperture.tv_deconvolve(np.ones((2, 2)), np.ones((1, 1)), weight=-1),
        lambda: aperture.register(np.zeros((2, 2)), np.zeros((2, 2))),
        lambda: aperture.superres(np.zeros((2, 3, 3)), 2, shifts=np.zeros((2, 2))),
        lambda: aperture.through_focus(clear_f2, w20_waves=[]),
        lambda: aperture.wiener(np.zeros((8, 8)), np.ones((3, 3))),
    ]
    for call in odd:
        try:
            call()
        except (ValueError, RuntimeError):
            pass
        except BaseException as e:  # a PanicException derives from BaseException
            pytest.fail(f"{type(e).__name__}: {e}")
