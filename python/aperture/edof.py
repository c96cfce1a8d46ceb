"""Extended depth of field: the digital-EDOF study of a design.

Restored quality over an object range for the clear lens, the lens stopped
down, a searched cubic phase mask and a log asphere, with one Wiener filter
per design and a noise-regime map (Dowski & Cathey, Appl. Opt. 34, 1859
(1995); Cossairt, Gupta & Nayar, "When does computational imaging improve
performance?", IEEE TIP 22, 447 (2013)).
"""

from __future__ import annotations

import json

from . import _native
from ._result import Result


def study(design, scene=None, depth=None, *, progress: bool = False, precision=None) -> Result:
    """The EDOF study of an imaging design with its ``[edof]`` settings
    (defaults when the file has none), as ``aperture edof``.

    Args:
        design: an :class:`aperture.Design` (imaging).
        scene: 2D array in [0, 1], one sample per study pixel (default: the
            ``[edof]`` scene file or its generated target).
        depth: optional depth map (m, ``inf`` = sky), the scene's shape.
        progress: show a progress bar on stderr.
        precision: ``"f64"`` or ``"f32"`` transforms for the study's PSF
            banks, blur and Wiener filter (None: the design's ``[sampling]
            precision``); noise, sums and scores stay float64, restored PSNR
            within 0.01 dB of f64.

    Returns a :class:`aperture.Result` with the fields of edof's
    summary.json (``.designs`` with each design's searched parameters and
    worst-case PSNR/SSIM, ``.regime_map`` (empty when the ``[edof]``
    regimes lists are), ``.gain_db``, …).

    Example:
        >>> s = aperture.edof.study(aperture.Design.from_toml("examples/edof_camera.toml"))
    """
    return Result(json.loads(_native.edof_native(design, scene, depth, progress, precision)))
