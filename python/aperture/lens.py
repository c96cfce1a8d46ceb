"""Real lenses: sequential ray tracing, Seidel sums, spots, the wavefront at
the exit pupil and Brady's lens-scale law (Optical Imaging and
Spectroscopy, §10.4.1, Figs. 10.23–10.24).

A lens design is a TOML file (or its text) with a ``[lens]`` section and
one ``[[lens.surface]]`` table per surface; see docs/design-file.md.
"""

from __future__ import annotations

import os
from os import PathLike
from pathlib import Path
import json

from . import _native
from ._result import Result, table


def _samples(opd_samples):
    """``opd_samples`` for the native layer: ``None`` (chosen) or a count."""
    if opd_samples is None:
        return None
    n = int(opd_samples)
    if n < 0:
        raise ValueError(f"invalid opd_samples = {n}: use 8..=2048 samples across the pupil, or None to have it chosen")
    return n


def _text(design) -> tuple[str, str]:
    """(TOML text, default name) of a path or of TOML text."""
    if isinstance(design, PathLike) or (isinstance(design, str) and "\n" not in design and "[lens]" not in design):
        p = Path(os.fspath(design))
        return p.read_text(encoding="utf-8"), p.stem
    if isinstance(design, str):
        return design, "lens"
    raise TypeError(f"design must be a path or TOML text, not {type(design).__name__}")


def trace(design, rays: int = 128, sampling: str = "uniform", opd_samples: int | None = None) -> Result:
    """Traces a lens design (``aperture lens``).

    Returns a :class:`aperture.Result` with the fields of summary.json
    (``.efl_mm``, ``.f_number``, ``.seidel`` with ``S1``…``S5`` and
    ``per_surface``, ``.wavefront_waves`` (``W040``…``W311``), ``.spots``
    (a list of dicts with ``field_deg``, ``wavelength_nm``, ``rms_um``,
    ``geo_um``, ``rms_chief_um``, ``rays``…), ``.airy_radius_um``,
    ``.opd``), the arrays ``.opd_waves`` (n × n, waves, 0 outside the pupil)
    and ``.psf`` (unit sum), and the table ``.mtf``. With ``opd_samples=None``
    a wavefront that needs more than 2048 samples (an image plane far from
    focus) has ``.psf`` and ``.mtf`` ``None``, ``opd["psf_strehl"]`` ``None``
    and a line in ``.warnings``; the rays' results stand.

    ``rays`` is the number of samples across the pupil (hexapolar:
    ``rays // 2`` rings). ``opd_samples`` is the number across the OPD map
    and the FFT pupil; ``None`` starts at 128 and raises it until the
    wavefront is resolved (at most 2048), a number is used as given and
    refused (``ValueError``) if the wavefront is undersampled on it.

    Example:
        >>> r = aperture.lens.trace("examples/cooke_triplet.toml")
        >>> round(r.efl_mm, 3)
        49.9998
    """
    text, name = _text(design)
    summary, opd, psf, mtf = _native.lens_trace_native(text, name, rays, sampling, _samples(opd_samples))
    return Result(json.loads(summary), opd_waves=opd, psf=psf, mtf=None if mtf is None else table(mtf))


def scale(design, scales, f_numbers, field_deg: float = 0.0, rays: int = 128) -> Result:
    """Brady's lens-scale law (``aperture lens-scale``): the lens scaled by
    each s and stopped to each N; best-focus RMS spot, Airy radius and
    Strehl per point (``.rows``), the crossover f-number per scale
    (``.crossover``) and the fitted exponent of N* ∝ s^p (``.exponent``,
    against ``.lohmann_exponent`` = 1/3).

    Example:
        >>> s = aperture.lens.scale("examples/singlet_lac9.toml", [1, 4, 16], [4, 8, 16])
        >>> s.exponent
    """
    text, name = _text(design)
    summary = _native.lens_scale_native(
        text, name, [float(x) for x in scales], [float(x) for x in f_numbers], float(field_deg), int(rays)
    )
    return Result(json.loads(summary))


def psf(design, field_deg: float | None = None, opd_samples: int | None = None, max_memory_gb: float = 8.0):
    """The lens as an imaging design (``aperture psf LENS.toml``): the
    polychromatic PSF at one field angle, the incoherent sum over the lens's
    wavelengths with its ``[lens] weights``, each wavelength's own traced OPD
    (referred to the primary chief ray, so lateral colour stays in).

    Returns an :class:`aperture.Psf` (``.data`` unit sum, ``.sample_um`` the
    image sample λ_min·N/Q, set by the shortest wavelength so that every
    wavelength is Nyquist-sampled, N the working f-number and Q = 2;
    ``.strehl``, ``.f_number``, ``.wavelength_nm`` the primary wavelength). ``field_deg=None`` is
    the lens's first field angle. Off axis the pattern is laid out on the
    flat image plane, stretched by the bundle's obliquity (about 1/cos θ'
    sagittally and 1/cos³ θ' tangentially; see docs/design-file.md), on the
    same grid; ``.image_stretch`` is that (s_x, s_y), (1, 1) on axis.

    Example:
        >>> p = aperture.lens.psf("examples/cooke_triplet.toml", field_deg=14)
        >>> p.data.shape
        (256, 256)
    """
    text, name = _text(design)
    fd = None if field_deg is None else float(field_deg)
    return _native.lens_psf_native(text, name, fd, _samples(opd_samples), float(max_memory_gb))


def through_focus(design, w20_waves=None, dz_um=None, field_deg: float | None = None,
                  opd_samples: int | None = None, monochromatic: bool = False, max_memory_gb: float = 8.0):
    """The lens through focus (``aperture through-focus LENS.toml``): planes
    as W20 in waves of the primary wavelength or as image-plane shifts Δz in
    µm (W20 = Δz/(8N²λ₀)), exactly one of the two. With several wavelengths
    each plane is the weighted sum over them of their PSFs at the same Δz,
    the Strehl ratio against the polychromatic diffraction-limited peak;
    ``monochromatic=True`` keeps the primary wavelength alone.

    Returns an :class:`aperture.ThroughFocus` (``.stack``, ``.strehl``,
    ``.dz_um``, ``.w20_waves``, ``.mtf``, ``.sample_um``).

    Example:
        >>> tf = aperture.lens.through_focus("examples/cooke_triplet.toml", dz_um=range(-200, 101, 10))
        >>> tf.dz_um[tf.strehl.argmax()]
    """
    text, name = _text(design)
    w = None if w20_waves is None else [float(x) for x in w20_waves]
    dz = None if dz_um is None else [float(x) for x in dz_um]
    fd = None if field_deg is None else float(field_deg)
    return _native.lens_through_focus_native(text, name, w, dz, fd, _samples(opd_samples),
                                             bool(monochromatic), float(max_memory_gb))


def edof(design, scene=None, *, progress: bool = False) -> Result:
    """The digital-EDOF study with the traced lens as its clear lens
    (``aperture edof LENS.toml``), with the lens file's ``[edof]`` settings
    (defaults when it has none). Every compared design carries the lens's
    wavefront at its minimum-RMS focus: the stopped designs re-traced at
    their f-number, the cubic and log-asphere masks added in the lens's
    circular stop. Monochromatic, at the primary wavelength, on the first
    field angle.

    Args:
        design: a lens design file's path or its TOML text (an ``[edof]``
            scene path is relative to the file, or to the working directory
            for text).
        scene: 2D array in [0, 1], one sample per study pixel (λN/2); default
            the ``[edof]`` scene or its target.
        progress: show a progress bar on stderr.

    Returns a :class:`aperture.Result` with the fields of edof's
    summary.json, as :func:`aperture.edof.study`, plus ``.lens.traced`` and
    each design's ``lens_wavefront`` (RMS and PV waves, focus shift mm).

    Example:
        >>> s = aperture.lens.edof("examples/cooke_triplet.toml")
    """
    text, name = _text(design)
    base = "."
    if isinstance(design, PathLike) or (isinstance(design, str) and "\n" not in design and "[lens]" not in design):
        base = os.fspath(Path(os.fspath(design)).parent)
    return Result(json.loads(_native.lens_edof_native(text, name, base, scene, progress)))
