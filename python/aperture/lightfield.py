"""Light fields from a camera array: refocus after capture, depth by
matching the frames, a volume of depth planes.

``frames`` is a ``(K, ny, nx)`` array (or a list of equal-size 2D arrays) in
lens order: frame ``k`` is lenslet ``k = a·n + b`` (row ``a``, column ``b``),
the order :func:`aperture.multiaperture.simulate` returns. The design is a
multiaperture :class:`aperture.Design` with a ``[camera]`` holding
``lens_pitch_mm``. Frame ``k`` sees a point at range ``z`` shifted by
``(b/n, a/n) − b_k·f/(z·Δ)`` pixels (``b_k = (b·p, a·p)``, ``f = M·F``,
``Δ = pixel_pitch_lambda_fnum·λ·N``). Depth ranges ``depths_m`` are
``(A, B, COUNT)`` in metres, both ends included, spaced evenly in ``1/z``.

Ng et al., Stanford CTSR 2005-02 (refocusing); Brady, Optical Imaging and
Spectroscopy, §10.4.3; docs/lightfield.md.
"""

from __future__ import annotations

import json

from . import _native
from ._result import Result

__all__ = ["refocus", "depth", "reconstruct"]


def refocus(design, frames, depths_m, *, focus_window_px: int = 3) -> Result:
    """The focal stack by shift-and-add at the ranges ``depths_m = (A, B, COUNT)``.

    Returns a :class:`aperture.Result` with ``.stack`` (planes, ny, nx),
    ``.all_in_focus``, ``.depth_from_focus_m`` (``inf`` where flat) and the
    summary (``.depths_m``, ``.camera``, ``.seconds``).

    Example:
        >>> r = aperture.lightfield.refocus(design, cap.frames, (2.0, 5.0, 16))
    """
    summary, stack, (aif, dff) = _native.lightfield_refocus_native(
        design, frames, tuple(depths_m), focus_window_px
    )
    return Result(json.loads(summary), stack=stack, all_in_focus=aif, depth_from_focus_m=dff)


def depth(design, frames, *, near_m=None, far_m=None, window_px: int = 2, min_confidence: float = 0.5) -> Result:
    """The range of every pixel of frame 0 by matching the frames.

    Searches from ``near_m`` (default ``camera.near_object_m``, else 1 m) to
    ``far_m`` (default ``inf``). Returns a :class:`aperture.Result` with
    ``.depth_m`` (``inf`` where unknown), ``.confidence`` and the summary
    (``.unknown_fraction``, ``.median_depth_m``, ``.candidate_step_per_m``, …).

    Example:
        >>> d = aperture.lightfield.depth(design, cap.frames)
    """
    summary, (z, conf) = _native.lightfield_depth_native(design, frames, near_m, far_m, window_px, min_confidence)
    return Result(json.loads(summary), depth_m=z, confidence=conf)


def reconstruct(design, frames, depths_m, method: str = "cgls", *, iterations=None, non_negative: bool = False) -> Result:
    """A volume of depth planes (``"backproject"``, ``"sart"``, ``"sirt"`` or
    ``"cgls"``) at ``depths_m = (A, B, COUNT)``.

    Returns a :class:`aperture.Result` with ``.volume`` (planes, ny, nx) and
    the summary (``.relative_residual``, ``.iterations``, ``.depths_m``).

    Example:
        >>> v = aperture.lightfield.reconstruct(design, cap.frames, (2.0, 5.0, 8), "cgls")
    """
    summary, vol = _native.lightfield_reconstruct_native(
        design, frames, tuple(depths_m), method, iterations, non_negative
    )
    return Result(json.loads(summary), volume=vol)
