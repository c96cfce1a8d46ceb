"""aperture: wave optics and computational-imaging design, from Python.

The same library as the ``aperture`` command line (Rust), with numpy arrays
in and out. Arrays are C-order ``(ny, nx)`` (``[row][column] = [y][x]``);
any numeric dtype is accepted and float64 arrays are returned; inputs are
never modified. Units are in the keyword names (``_mm``, ``_um``, ``_nm``,
``_waves``). Bad input raises ``ValueError`` naming the argument, the
value and the fix; anything else raises ``RuntimeError``. The GIL is
released while the library computes, so threads run calls in parallel.

Designs::

    d = aperture.Design.from_toml("examples/clear_f2.toml")
    d2 = d.with_(f_number=2.8)

Optics: :func:`dof`, :func:`psf`, :func:`mtf`, :func:`through_focus`.
Restoration: :func:`wiener`, :func:`richardson_lucy`, :func:`tv_deconvolve`,
:func:`convolve`. Registration and superresolution: :func:`register`,
:func:`superres`. Studies: :mod:`aperture.multiaperture`,
:mod:`aperture.edof`, :func:`report`. Design sweeps (points for Dask or any
executor, the local runner, the merged table): :mod:`aperture.sweep`.
Tomography: :mod:`aperture.tomography`. Light fields: :mod:`aperture.lightfield`.
"""

from __future__ import annotations

from os import PathLike
from typing import Sequence

from . import _native
from ._native import (
    Design,
    Mtf,
    Psf,
    ThroughFocus,
    convolve,
    dof,
    mtf,
    psf,
    register,
    richardson_lucy,
    through_focus,
    tv_deconvolve,
    wiener,
)
from ._result import Result

__version__: str = _native.__version__

__all__ = [
    "Design",
    "Psf",
    "Mtf",
    "ThroughFocus",
    "Result",
    "SuperresResult",
    "dof",
    "psf",
    "mtf",
    "through_focus",
    "wiener",
    "richardson_lucy",
    "tv_deconvolve",
    "convolve",
    "register",
    "superres",
    "report",
    "multiaperture",
    "edof",
    "sweep",
    "tomography",
    "cassi",
    "lens",
    "__version__",
    "lightfield",
]


class SuperresResult(Result):
    """The result of :func:`superres`: ``.image`` (the reconstruction),
    ``.shifts`` ((k, 2) rows of (dy, dx), the registration convention),
    ``.noise_sigma``, ``.lambda_`` and every field of superres's
    summary.json (``.method``, ``.iterations``, ``.residual``,
    ``.registration``, and with a truth ``.psnr_db``, ``.ssim``,
    ``.gain_over_bicubic_db``)."""


def superres(
    frames,
    scale: int,
    shifts=None,
    method: str = "tikhonov",
    cutoff: float | None = None,
    sigma: float | None = None,
    *,
    fill_factor: float = 1.0,
    lambda_: float | None = None,
    lambda_rule: str = "gradient-prior",
    iterations: int | None = None,
    register: str = "phase",
    truth=None,
) -> SuperresResult:
    """Superresolution: several shifted low-resolution frames into one image
    ``scale`` times finer.

    The frames are registered against frame 0 (phase correlation, or
    ``register="com"`` for centre of mass) unless ``shifts`` gives them,
    then reconstructed by ``method``: ``"tikhonov"`` (CG least squares with
    a gradient prior, the default), ``"tv"`` (total variation),
    ``"shift-add"``, ``"median"``, ``"interpolate"`` or ``"bicubic"`` (the
    baseline, frame 0 upsampled). The forward model is box pixels of
    ``fill_factor`` after an optional diffraction blur with the incoherent
    cutoff ``cutoff`` in cycles per low-resolution pixel (Brady, Optical
    Imaging and Spectroscopy, §10.4; Park, Park & Kang, IEEE Signal
    Processing Magazine 20(3), 21 (2003)). ``sigma`` is the frames' noise
    standard deviation (default: estimated); λ is ``lambda_`` or chosen by
    ``lambda_rule`` (``"gradient-prior"``: λ = σ²/ŝ²; ``"discrepancy"``:
    Morozov). With ``truth`` (the high-resolution scene) the result holds
    PSNR/SSIM against it and against bicubic.

    Args:
        frames: (k, ny, nx) array or list of k equal-size 2D frames.
        scale: integer upsampling factor, 1 to 16.
        shifts: optional (k, 2) rows of (dy, dx) in :func:`register`'s
            convention (the shift that registers frame i onto frame 0).

    Example:
        >>> cap = aperture.multiaperture.simulate(design, scene)
        >>> r = aperture.superres(cap.frames, cap.scale, cutoff=cap.optical_cutoff_cyc_per_lowres_px)
        >>> r.image.shape
    """
    summary_json, image, used = _native.superres_native(
        frames,
        scale,
        shifts,
        method,
        cutoff,
        fill_factor,
        sigma,
        lambda_,
        lambda_rule,
        iterations,
        register,
        truth,
    )
    import json

    summary = json.loads(summary_json)
    summary.pop("shifts", None)
    return SuperresResult(summary, image=image, shifts=used)


def report(
    designs: Sequence[Design] = (),
    out_dir: str | PathLike = "report",
    *,
    progress: bool = False,
    max_memory_gb: float = 8.0,
) -> Result:
    """The architect's report: one self-contained HTML page,
    ``out_dir/index.html``, with ``report.json`` and every figure's data
    beside it, exactly as ``aperture report`` writes them. Designs may be
    imaging and multiaperture designs; none gives the embedded defaults
    (clear, cubic and log-asphere f/2 lenses and a 4×4 TOMBO array). Files
    are written atomically. Returns report.json as a :class:`Result`.

    Example:
        >>> r = aperture.report([aperture.Design.from_toml("examples/clear_f2.toml")], "out")
    """
    import json

    text = _native.report_native(list(designs), out_dir, progress, max_memory_gb)
    return Result(json.loads(text))


from . import cassi, edof, lens, multiaperture, sweep, tomography  # noqa: E402  (submodules use the names above)
from . import figures  # noqa: E402
from . import lightfield  # noqa: E402
