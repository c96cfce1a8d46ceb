"""aperture.figures: every figure's checks hold from Python, with the
numbers of the chapter's claims, and the data come as numpy arrays."""

from __future__ import annotations

import numpy as np
import pytest

import aperture


def check(fig, name):
    for c in fig["checks"]:
        if c["name"] == name:
            return c
    raise KeyError(name)


def test_ids_and_unknown():
    ids = aperture.figures.ids()
    assert ids[:3] == ["10.2", "10.3", "10.4"]
    assert "dowski-cathey" in ids and "10.31" in ids
    with pytest.raises(ValueError, match="10.2"):
        aperture.figures.figure("10.99")


def test_airy_depth_ratio_and_maps():
    f = aperture.figures.figure("10.2")
    assert all(c["holds"] for c in f["checks"])
    r = check(f, "depth ratio Δx = 4 λ / 2 λ")["value"]
    assert abs(r / 4.0 - 1.0) < 0.02
    (panel,) = f["panels"]
    assert panel["kind"] == "maps" and panel["x"]["unit"] == "λ"
    m = panel["maps"][0]
    assert isinstance(m["values"], np.ndarray)
    assert m["values"].shape == (m["y"].size, m["x"].size)
    # normalised to 1 on axis at focus, the middle of the grid
    assert abs(m["values"][m["y"].size // 2, m["x"].size // 2] - 1.0) < 1e-9


def test_psf_against_defocus_curves():
    f = aperture.figures.figure("10.4")
    assert all(c["holds"] for c in f["checks"])
    assert check(f, "clear: u_z F of the best-focus curve")["value"] == 0.0
    a = f["panels"][0]
    assert len(a["series"]) == 13
    assert isinstance(a["series"][0]["y"], np.ndarray)
    assert any(p["reconstructed"] for p in f["parameters"])


def test_comp_i_analogue():
    f = aperture.figures.figure("10.33")
    # every check holds but the text's reduced-model claim, which the
    # simulation computes and does not reproduce (docs/figures.md)
    failing = [c["name"] for c in f["checks"] if not c["holds"]]
    assert len(failing) == 1 and failing[0].startswith("reduced model")
    assert 0.9 < check(f, failing[0])["value"] < 1.1
    dark = check(f, "dark-frame corrected: banding / uniform system's banding")
    assert dark["holds"]
    r = check(f, "σ₁ with / without non-uniformity")["value"]
    assert r > 1.2
    spectra, clean, nonuniform, recon = f["panels"]
    assert spectra["kind"] == "lines" and spectra["log_y"]
    assert nonuniform["maps"][0]["values"].shape == (50, 50)
    assert len(recon["maps"]) == 5
