"""Parallel-beam projection tomography with scikit-image's conventions.

Sinograms are ``(detectors, angles)`` with as many detectors as the image
side ``N``; angles are in degrees; only the inscribed circle (radius
``N/2`` about pixel ``(N/2, N/2)``) is projected and reconstructed, as
scikit-image's ``circle=True``. :func:`radon` and :func:`iradon` take
scikit-image's arguments and return the same arrays (to rounding);
:func:`reconstruct` runs FBP, SART (scikit-image's ``iradon_sart``), SIRT,
CGLS or TV and scores the result against a truth.

Kak & Slaney, Principles of Computerized Tomographic Imaging (1988), ch. 3
and 7; Andersen & Kak, Ultrasonic Imaging 6, 81 (1984) (SART); Brady,
Optical Imaging and Spectroscopy, §10.4.3.
"""

from __future__ import annotations

from . import _native
from ._native import iradon, radon
from ._result import Result

__all__ = ["radon", "iradon", "reconstruct"]


def reconstruct(
    sinogram,
    theta=None,
    method: str = "fbp",
    *,
    filter_name: str = "ramp",
    iterations: int | None = None,
    non_negative: bool = False,
    truth=None,
) -> Result:
    """Reconstruct an ``N×N`` image from a ``(N, angles)`` sinogram.

    ``method``: ``"fbp"`` (filtered backprojection with ``filter_name``),
    ``"sart"`` (relaxation 0.15, golden-section order; ``iterations``
    sweeps, default 1), ``"sirt"`` (default 200), ``"cgls"`` (default 20)
    or ``"tv"`` (TV-regularised least squares by FISTA, default 50).
    ``theta`` in degrees defaults to ``linspace(0, 180, angles,
    endpoint=False)``. ``non_negative`` clips the estimate at zero. With
    ``truth`` (scaled to [0, 1] for the scores) the result has ``psnr_db``
    (peak 1), ``rms_error`` and ``ssim``.

    Returns a :class:`aperture.Result` with ``.image``, ``.method``,
    ``.iterations``, ``.residual`` (‖R·x − b‖/‖b‖), ``.seconds`` and the
    scores.

    Example:
        >>> r = aperture.tomography.reconstruct(sino, method="sart", iterations=2, truth=phantom)
        >>> r.rms_error
    """
    image, its, residual, seconds, quality = _native.reconstruct_native(
        sinogram, theta, method, filter_name, iterations, non_negative, truth
    )
    summary = {"method": method, "iterations": its, "residual": residual, "seconds": seconds}
    if method == "fbp":
        summary["filter"] = filter_name
    if quality is not None:
        summary["psnr_db"], summary["rms_error"], summary["ssim"] = quality
    return Result(summary, image=image)
