"""Multiaperture (TOMBO) imaging: a lenslet array against the single
aperture, and its simulated capture.

Brady, Optical Imaging and Spectroscopy, §10.4 (the STF, aliasing and the
excess noise factor of lenslet arrays); Tanida et al., Appl. Opt. 40, 1806
(2001) (TOMBO).
"""

from __future__ import annotations

import json

from . import _native
from ._result import Result, table


def analyze(design) -> Result:
    """The array's system transfer function (STF) and Wiener MSE, with and
    without aliasing, against the single aperture of the same f-number and
    light collection (``aperture multiaperture analyze``).

    Returns a :class:`aperture.Result` with the fields of summary.json
    (``.crossover``, ``.excess_noise_factor``, …) and the tables ``.stf``
    and ``.mse`` as dicts of float64 columns (u_cutoff, stf_array, …).

    Example:
        >>> a = aperture.multiaperture.analyze(aperture.Design.from_toml("examples/tombo_analysis_a.toml"))
        >>> a.stf["stf_array"][:3]
    """
    summary, stf, mse = _native.analyze_native(design)
    return Result(json.loads(summary), stf=table(stf), mse=table(mse))


def simulate(design, scene, depth=None, seed: int = 1, *, fixed_pattern=None) -> Result:
    """The simulated capture of a TOMBO lenslet array: one low-resolution
    frame per lenslet, with diffraction, box pixels, sub-pixel shifts,
    detector noise and, with ``depth`` (object distances in metres, one per
    scene pixel, ``inf`` for the sky), each lenslet's parallax.
    ``fixed_pattern=(gain_std, offset_std)`` adds a per-pixel gain and
    offset. The scene is in [0, 1] (fractions of full well). Deterministic
    for a given ``seed``.

    Returns a :class:`aperture.Result` with the fields of simulate's
    summary.json (``.scale``, ``.optical_cutoff_cyc_per_lowres_px``,
    ``.noise_sigma``, …), ``.frames`` (k, ny, nx), ``.shifts`` (k, 2) as
    (dy, dx) in :func:`aperture.register`'s convention and ``.truth`` (the
    scene on the reconstruction grid).

    Example:
        >>> cap = aperture.multiaperture.simulate(design, scene, seed=3)
    """
    summary, frames, shifts, truth = _native.simulate_native(design, scene, depth, seed, fixed_pattern)
    return Result(json.loads(summary), frames=frames, shifts=shifts, truth=truth)
