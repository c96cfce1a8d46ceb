"""Shared fixtures: the repository's example designs and test images."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"


@pytest.fixture(scope="session")
def clear_f2():
    import aperture

    return aperture.Design.from_toml(EXAMPLES / "clear_f2.toml")


@pytest.fixture(scope="session")
def camera():
    """The 512² CC0 camera image of data/images (license in data/images/LICENSES.md), in [0, 1]."""
    from PIL import Image  # Pillow comes with scikit-image

    return np.asarray(Image.open(REPO / "data" / "images" / "camera.png"), dtype=np.float64) / 255.0


def peer(module: str):
    """Import a cross-check peer (prysm, scikit-image). scripts/python-check.sh
    installs them and sets APERTURE_REQUIRE_PEERS=1, so there a missing peer
    fails the test instead of skipping it; elsewhere the test is skipped."""
    import importlib
    import os

    if os.environ.get("APERTURE_REQUIRE_PEERS") == "1":
        return importlib.import_module(module)
    return pytest.importorskip(module)


def close_to_golden(value, golden, path="", rel=1e-9, abs_=1e-12):
    """Field-by-field comparison with the Rust golden test's tolerance."""
    if isinstance(golden, dict):
        assert isinstance(value, dict), path
        assert set(value) == set(golden), (path, set(value) ^ set(golden))
        for k in golden:
            close_to_golden(value[k], golden[k], f"{path}.{k}", rel, abs_)
    elif isinstance(golden, list):
        assert len(value) == len(golden), path
        for i, (v, g) in enumerate(zip(value, golden)):
            close_to_golden(v, g, f"{path}[{i}]", rel, abs_)
    elif isinstance(golden, float) and not isinstance(golden, bool):
        assert abs(value - golden) <= abs_ + rel * abs(golden), (path, value, golden)
    else:
        assert value == golden, (path, value, golden)
