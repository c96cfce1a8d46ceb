"""Light fields from Python: the frames of multiaperture.simulate with a
three-plane depth map, refocused, their depth and a volume; bad input."""

from __future__ import annotations

import numpy as np
import pytest

import aperture
from conftest import EXAMPLES

PLANES_M = (2.2, 3.1, 4.6)


def capture(camera):
    design = aperture.Design.from_toml(EXAMPLES / "tombo.toml")
    cols = np.arange(512) * 3 // 512
    z = np.tile(np.array(PLANES_M)[cols], (512, 1))
    return design, aperture.multiaperture.simulate(design, camera, depth=z, seed=9)


def test_depth_recovers_each_plane_within_its_step(camera):
    design, cap = capture(camera)
    d = aperture.lightfield.depth(design, cap.frames)
    assert d.depth_m.shape == d.confidence.shape == (128, 128)
    for p, zp in enumerate(PLANES_M):
        block = d.depth_m[:, p * 128 // 3 + 8 : (p + 1) * 128 // 3 - 8]
        med = np.median(block[np.isfinite(block)])
        assert abs(med - zp) <= zp * zp * d.candidate_step_per_m, (zp, med)


def test_refocus_and_reconstruct_shapes_and_residual(camera):
    design, cap = capture(camera)
    r = aperture.lightfield.refocus(design, cap.frames, (2.2, 4.6, 4))
    assert r.stack.shape == (4, 128, 128)
    assert np.isclose(r.depths_m[0], 2.2) and np.isclose(r.depths_m[-1], 4.6)
    v = aperture.lightfield.reconstruct(design, cap.frames, (2.2, 4.6, 3), "cgls", iterations=5)
    assert v.volume.shape == (3, 128, 128)
    assert v.relative_residual < 0.2


def test_bad_input_is_a_value_error(camera):
    design, cap = capture(camera)
    with pytest.raises(ValueError, match="depths_m"):
        aperture.lightfield.refocus(design, cap.frames, (0.0, 4.0, 3))
    with pytest.raises(ValueError, match="FRAMES"):
        aperture.lightfield.depth(design, cap.frames[:15])
    with pytest.raises(ValueError, match="method"):
        aperture.lightfield.reconstruct(design, cap.frames, (2.0, 4.0, 3), "fbp")
