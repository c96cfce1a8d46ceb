#!/usr/bin/env python3
"""Put aperture's criterion medians next to the Python peers' medians.

Inputs
  * our side: criterion's output tree (default <repo>/target/criterion). Each
    benchmark leaves <group>/<function>/new/benchmark.json (with "full_id") and
    <group>/<function>/new/estimates.json whose median.point_estimate is in ns.
  * peer side: the CSV printed by peers_optics.py (`workload,library,median_s,notes`,
    '#' comment lines allowed), as captured by bench/compare.sh in
    bench-results/peers.csv (falls back to bench-results/bench.csv), and the CSV of
    bench/peers_restore.py (bench-results/peers_restore.csv), of
    bench/peers_registration.py (bench-results/peers_registration.csv) and of
    bench/peers_superres.py (bench-results/peers_superres.csv); pass --peers for each.
  * groups: `optics` (benches/optics.rs, W1-W4), `restore` (benches/restore.rs, R1-R3) and,
    for the superres suite, `registration` (benches/registration.rs, S1), `superres`
    (benches/superres.rs, S2) and `tsvd` (crates/aperture-tsvd/benches/tsvd.rs, S3); a suite
    with no results on either side is left out of the report.

Output: one Markdown table per workload (our median, each peer's median, the
ratio peer/ours = how many times faster we are), the fastest peer, and W2/W3
against our FFT floor. Printed on stdout and written to bench-results/compare.md.

Standard library only.
"""
import argparse
import datetime as dt
import json
import math
import os
import platform
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Workload table: (title, our benchmark function, peers' workload name, description)
WORKLOADS = [
    ("W1", "w1_psf512", "psf512",
     "clear circular pupil, 512 across, Q=2 (1024² FFT), unit-sum PSF"),
    ("W2", "w2_through_focus_41x256", "through_focus_41x256",
     "41 defocus planes W20∈[−2, 2] waves, circular pupil 256 across, Q=2, PSF + 2D MTF per plane"),
    ("W3", "w3_cubic_mtf_41x256", "cubic_mtf_41x256",
     "as W2 with a square aperture and a 20-wave cubic phase"),
    ("W4 512²", "w4_fft2_512", "fft2_512", "bare 2D complex FFT, 512²"),
    ("W4 1024²", "w4_fft2_1024", "fft2_1024", "bare 2D complex FFT, 1024²"),
    ("W4 2048²", "w4_fft2_2048", "fft2_2048", "bare 2D complex FFT, 2048²"),
]

# Peer rows that are shown but do not do the same work as ours, so they are not
# eligible for "fastest peer" (they get their own mention instead).
NOT_EQUIVALENT = {
    "-rfft": "half-spectrum MTF (rfft2), less work",
    "-c64": "complex64, half the precision",
    "aperture-python": "ours, called from Python (the cost of the binding), not a peer",
}
# Rows of ours in a peer file (bench/peers_python.py): shown, never the fastest row.
OURS_PREFIX = "aperture-"
# The same, for one (workload, library) pair exactly.
NOT_EQUIVALENT_EXACT = {
    ("wiener_2048", "scikit-image"): "default Laplacian regulariser: a different filter (same cost class)",
    ("register16_256", "scikit-image-nonorm"): "plain cross-correlation (normalization=None): another estimator",
}

# Restoration workloads (issue 3 §8): criterion group `restore` (benches/restore.rs)
# against bench/peers_restore.py.
RESTORE_WORKLOADS = [
    ("R1", "wiener_2048", "wiener_2048",
     "Wiener deconvolution of a 2048² synthetic image (periodically blurred) with the 128² "
     "defocus PSF (circular pupil 64 across, Q=2, W20 = 1 wave); ours: flat K = 1e-3"),
    ("R2", "rl50_1024", "rl50_1024",
     "50 Richardson–Lucy iterations on 1024², same PSF"),
    ("R3", "layers16_1024", "layers16_1024",
     "image formation, 1024² scene in 16 depth layers: Σ_l conv(mask_l·image, psf_l), "
     "W20_l = linspace(−2, 2, 16), 128² PSFs"),
]
RESTORE_EXTRA = {
    "wiener_2048": [("wiener_prior_2048",
                     "our Wiener with a power-law prior fitted to the image (ratio to the flat-K row)"),
                    ("wiener_prior_2048_cached",
                     "the same prior fitted once per scene (`Wiener::prepare_for_scene`), "
                     "then one frame restored with it"),
                    ("wiener_2048_f32", "the flat-K row with f32 transforms (`Precision::F32`)"),
                    ("wiener_prior_2048_cached_f32", "the cached-prior row with f32 transforms")],
}
# (our benchmark, peer workload, peer library, required peer/ours)
RESTORE_TARGETS = [
    ("wiener_2048", "wiener_2048", "scikit-image", 5.0),
    ("wiener_2048", "wiener_2048", "scikit-image-flatreg", 5.0),
    ("wiener_prior_2048", "wiener_2048", "scikit-image", 5.0),
    ("wiener_prior_2048_cached", "wiener_2048", "scikit-image", 3.0),
    ("rl50_1024", "rl50_1024", "scikit-image", 5.0),
    ("layers16_1024", "layers16_1024", "scipy.signal.fftconvolve", 3.0),
]

# Superresolution workloads (issue 4 §6): criterion groups `registration` (benches/registration.rs)
# and `tsvd` (crates/aperture-tsvd/benches/tsvd.rs) against bench/peers_registration.py (S1, S3),
# and `superres` (benches/superres.rs) against bench/peers_superres.py (S2).
SUPERRES_WORKLOADS = [
    ("S1", "s1_register16_256", "register16_256",
     "registration of 16 frames of 256² (central crop of camera.png, exact Fourier shifts in "
     "[−3, 3) px) against the reference, phase correlation refined to 1/100 px; ours: "
     "`register_all` (Hann window, phase normalisation, band limit 0.6), rayon across frames"),
    ("S2", "cg_1024", "cg_1024",
     "30 CG iterations of Tikhonov least squares (AᵀA + λLᵀL)x = Aᵀy, λ = 1e-3, on the 4×4 TOMBO "
     "capture (16 frames of 256², diffraction cutoff 1.5 cyc/px, box pixels, 40 dB) reconstructed "
     "on the 1024² fine grid; both sides apply the same Fourier-fold operator; ours: "
     "`LeastSquares::solve` (tolerance 0)"),
    ("S3", "s3_svd_2025x2500", "svd_2025x2500",
     "thin SVD of the 2025 × 2500 point-scan matrix of a 3×3 shift/box/blur array "
     "(50×50 object, 15×15 sub-images); ours: faer via `Tsvd::new`"),
]
SUPERRES_EXTRA = {
    "s1_register16_256": [("s1_register16_256_1thread", "one rayon thread (ratio to our main row)")],
    "s3_svd_2025x2500": [("s3_characterise_50x50",
                          "building H by the point-source scan, no peer (ratio to the SVD)")],
}
# (our benchmark, peer workload, peer library, required peer/ours)
SUPERRES_TARGETS = [
    ("s1_register16_256", "register16_256", "scikit-image", 3.0),
    ("s1_register16_256_1thread", "register16_256", "scikit-image", 1.0),
    ("cg_1024", "cg_1024", "numpy", 3.0),
    ("cg_1024", "cg_1024", "scipy.fft-w2", 3.0),
    ("s3_svd_2025x2500", "svd_2025x2500", "numpy.linalg.svd", 1.0),
]

# Tomography workloads: criterion group `tomography` (crates/aperture-tomography/benches/tomography.rs)
# against bench/peers_tomography.py (scikit-image's radon, iradon, iradon_sart).
TOMOGRAPHY_WORKLOADS = [
    ("T1", "radon_400_400", "radon_400_400",
     "parallel-beam Radon transform (bilinear, circle=True) of a 400² disc phantom at 400 angles "
     "over [0°, 180°); ours: `radon::forward`, rayon over angles"),
    ("T2", "fbp_400_400", "fbp_400_400",
     "filtered backprojection (ramp, zero-padded FFT filter, linear interpolation) of the T1 "
     "sinogram; ours: `fbp::reconstruct`, rayon over row blocks"),
    ("T3", "sart10_160", "sart10_160",
     "10 SART sweeps (relaxation 0.15, golden-section order) on a 160² phantom at 160 angles; "
     "ours: `Sart::run`, ray sums of a projection in parallel (AVX2 when present), the spread in ray order"),
]
# (our benchmark, peer workload, peer library, required peer/ours)
TOMOGRAPHY_TARGETS = [
    ("radon_400_400", "radon_400_400", "scikit-image", 10.0),
    ("fbp_400_400", "fbp_400_400", "scikit-image", 10.0),
    ("sart10_160", "sart10_160", "scikit-image", 5.0),
]

# W2/W3 need 41 planes × 2 FFTs of 512² (pupil -> field, PSF -> OTF).
FFTS_PER_STACK = 82


# ---------------------------------------------------------------- reading
def criterion_home():
    if os.environ.get("CRITERION_HOME"):
        return os.environ["CRITERION_HOME"]
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(REPO, "target")
    return os.path.join(target, "criterion")


def read_ours(root, group):
    """Map function name -> (median seconds, mtime of estimates.json, full id)."""
    found = {}
    if not os.path.isdir(root):
        return found
    for dirpath, _dirs, files in os.walk(root):
        if os.path.basename(dirpath) != "new" or "estimates.json" not in files:
            continue
        bench_dir = os.path.dirname(dirpath)
        full_id = os.path.relpath(bench_dir, root).replace(os.sep, "/")
        meta = os.path.join(dirpath, "benchmark.json")
        if os.path.exists(meta):
            try:
                with open(meta) as f:
                    full_id = json.load(f).get("full_id") or full_id
            except (OSError, ValueError):
                pass
        if "/" not in full_id:
            continue
        grp, func = full_id.split("/", 1)
        if grp != group:
            continue
        est_path = os.path.join(dirpath, "estimates.json")
        try:
            with open(est_path) as f:
                ns = float(json.load(f)["median"]["point_estimate"])
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"compare: cannot read {est_path}: {e}", file=sys.stderr)
            continue
        found[func] = (ns * 1e-9, os.path.getmtime(est_path), full_id)
    return found


def read_peers(paths):
    """Map workload -> {library: (median seconds or nan, notes)}, in file order."""
    rows = {}
    meta = []
    for path in paths:
        with open(path, newline="") as f:
            for line in f:
                line = line.rstrip("\n")
                if not line.strip():
                    continue
                if line.startswith("#"):
                    meta.append(line.lstrip("# ").strip())
                    continue
                parts = line.split(",", 3)  # notes may contain commas
                if len(parts) < 3 or parts[0] == "workload":
                    continue
                wl, lib, med = parts[0].strip(), parts[1].strip(), parts[2].strip()
                notes = parts[3].strip() if len(parts) > 3 else ""
                try:
                    val = float(med)
                except ValueError:
                    val = math.nan
                if not (val > 0) or "FAILED" in notes:
                    val = math.nan
                rows.setdefault(wl, {})[lib] = (val, notes)
    return rows, meta


# ---------------------------------------------------------------- formatting
def fmt_time(s):
    if s is None or not math.isfinite(s):
        return "—"
    if s >= 1.0:
        return f"{s:.3g} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} µs"


def fmt_ratio(r):
    if r is None or not math.isfinite(r):
        return "—"
    return f"{r:.3g}×" if r < 100 else f"{r:.0f}×"


def short_notes(notes):
    """Keep the peer's own description, drop timing details (n=, min=, checks)."""
    if notes.startswith("FAILED"):
        return notes[len("FAILED"):].strip()[:100].replace("|", "/") or "failed"
    keep = []
    for tok in notes.split():
        if tok.startswith(("n=", "min=", "peak", "mtf(", "d_ref=", "d_flat=")):
            break
        keep.append(tok)
    return " ".join(keep).replace("|", "/")


def agreement(notes):
    """The peer script's own cross-check against its numpy reference, if any."""
    for tok in notes.split():
        if tok.startswith(("peak/ref-1=", "d_ref=", "d_flat=")):
            return (tok.replace("peak/ref-1=", "peak vs ref: ").replace("d_ref=", "MTF vs ref: ")
                    .replace("d_flat=", "vs numpy flat-K: "))
    return ""


def caveat(lib, workload=None):
    if (workload, lib) in NOT_EQUIVALENT_EXACT:
        return NOT_EQUIVALENT_EXACT[(workload, lib)]
    for key, why in NOT_EQUIVALENT.items():
        if key in lib:
            return why
    return ""


def ratio(peer, ours):
    if ours is None or peer is None or not (math.isfinite(peer) and math.isfinite(ours)) or ours <= 0:
        return None
    return peer / ours


def verdict(r):
    if r is None:
        return ""
    if r >= 1:
        return f"we are {fmt_ratio(r)} faster"
    return f"we are {fmt_ratio(1 / r)} slower"


# ---------------------------------------------------------------- report
def f32_targets(ours, peers):
    """The issue-16 performance targets of the wave core as one table of ratios."""
    def fastest(wl, pick):
        rows = [(lib, s) for lib, (s, _) in peers.get(wl, {}).items()
                if math.isfinite(s) and pick(lib)]
        return min(rows, key=lambda r: r[1]) if rows else (None, None)
    w1_32 = ours.get("w1_psf512_f32", (None,))[0]
    w2 = ours.get("w2_through_focus_41x256", (None,))[0]
    w2_32 = ours.get("w2_through_focus_41x256_f32", (None,))[0]
    floor = ours.get("w2_fft_floor", (None,))[0]
    prysm = fastest("through_focus_41x256", lambda lib: lib.startswith("prysm") and not caveat(lib, "through_focus_41x256"))
    f64_peer = fastest("through_focus_41x256", lambda lib: not caveat(lib, "through_focus_41x256"))
    # the peer script emits W1 in complex64 as its own workload `psf512_c64` (key W1f, run with W1);
    # older scripts tagged the library "-c64" under `psf512`
    c64 = fastest("psf512_c64", lambda lib: True)
    if c64[0] is None:
        c64 = fastest("psf512", lambda lib: "-c64" in lib)
    else:
        c64 = (f"{c64[0]} (complex64)", c64[1])
    rows = [
        ("W2 f64 / `w2_fft_floor` (ours / floor)", "—", ratio(w2, floor), "≤ 1.5×", lambda r: r <= 1.5),
        ("W2 f64 vs prysm", prysm[0], ratio(prysm[1], w2), "≥ 5×", lambda r: r >= 5),
        ("W2 f32 vs prysm", prysm[0], ratio(prysm[1], w2_32), "≥ 8×", lambda r: r >= 8),
        ("W2 f32 vs fastest f64 peer", f64_peer[0], ratio(f64_peer[1], w2_32), "≥ 4×", lambda r: r >= 4),
        ("W1 f32 vs fastest complex64 row", c64[0], ratio(c64[1], w1_32), "≥ 2×", lambda r: r >= 2),
    ]
    out = ["## Wave-core targets (issue 16)", "",
           "| target | against | ratio (peer / ours) | goal | met |",
           "|---|---|---:|---|---|"]
    for name, lib, r, goal, ok in rows:
        met = "—" if r is None else ("yes" if ok(r) else "**no**")
        out.append(f"| {name} | {lib or '—'} | {fmt_ratio(r)} | {goal} | {met} |")
    out.append("")
    return out


def python_overhead(ours, ours_restore, peers):
    """Issue 16: our calls from Python (rows `aperture-python` of bench/peers_python.py)
    against the same workload in the Rust bench; the goal is within 1.1×."""
    rows = [("W1", "psf512", ours.get("w1_psf512", (None,))[0]),
            ("W2", "through_focus_41x256", ours.get("w2_through_focus_41x256", (None,))[0]),
            ("R1", "wiener_2048", ours_restore.get("wiener_2048", (None,))[0])]
    out = ["## Python call overhead (issue 16)", "",
           "| workload | Rust bench | from Python | Python / Rust | goal | met |",
           "|---|---:|---:|---:|---|---|"]
    shown = False
    for key, wl, rust in rows:
        py = peers.get(wl, {}).get("aperture-python", (None, ""))[0]
        if rust is None and py is None:
            continue
        shown = True
        r = ratio(py, rust)
        met = "—" if r is None else ("yes" if r <= 1.1 else "**no**")
        out.append(f"| {key} | {fmt_time(rust)} | {fmt_time(py)} | {fmt_ratio(r)} | ≤ 1.1× | {met} |")
    out.append("")
    out.append("From Python: the design checked, the arrays converted and returned as numpy "
               "(bench/peers_python.py), medians of the same workloads as the Rust benches.")
    out.append("")
    return out if shown else []


def workload_sections(workloads, ours, peers, since, extra_rows):
    """One Markdown section per workload, plus the rows of the summary table.

    extra_rows maps our main benchmark to further benchmarks of ours shown in its
    section: {main_fn: [(fn, note), ...]} (their ratio is to our main row)."""
    summary = []
    sections = []
    for title, fn, wl, desc in workloads:
        mine = ours.get(fn)
        mine_s = mine[0] if mine else None
        prow = peers.get(wl, {})
        sec = [f"## {title} — `{fn}` vs `{wl}`", "", desc + ".", ""]
        if mine is None and not prow:
            sec.append("_no results on either side_")
            sections.append(sec)
            summary.append((title, None, None, None, None))
            continue
        sec.append("| implementation | median | peer / ours | check | notes |")
        sec.append("|---|---:|---:|---|---|")
        tag = ""
        if mine and since is not None and mine[1] < since:
            tag = " (stale: " + dt.datetime.fromtimestamp(mine[1]).strftime("%Y-%m-%d %H:%M") + ")"
        sec.append(f"| **aperture** `{fn}` | **{fmt_time(mine_s)}** | {'1×' if mine else '—'} | | "
                   f"{'criterion median' + tag if mine else 'not measured'} |")
        for efn, enote in extra_rows.get(fn, []):
            if efn in ours:
                g = ours[efn][0]
                sec.append(f"| aperture `{efn}` | {fmt_time(g)} | {fmt_ratio(ratio(g, mine_s))} | | {enote} |")
        best = None      # fastest equivalent peer
        best_any = None  # fastest of all peer rows
        for lib, (sec_s, notes) in prow.items():
            r = ratio(sec_s, mine_s)
            why = caveat(lib, wl)
            if math.isfinite(sec_s):
                shown = fmt_time(sec_s)
                note = short_notes(notes)
                if why:
                    note = f"*{why}*; {note}" if note else f"*{why}*"
                if not why and (best is None or sec_s < best[1]):
                    best = (lib, sec_s)
                if not lib.startswith(OURS_PREFIX) and (best_any is None or sec_s < best_any[1]):
                    best_any = (lib, sec_s)
            else:
                shown = "FAILED"
                note = short_notes(notes) or "no timing"
            sec.append(f"| {lib} | {shown} | {fmt_ratio(r)} | {agreement(notes)} | {note} |")
        sec.append("")
        if best:
            r = ratio(best[1], mine_s)
            line = f"Fastest peer: **{best[0]}** ({fmt_time(best[1])})"
            if r is not None:
                line += f": {verdict(r)}"
            sec.append(line + ".")
            if best_any and best_any[0] != best[0]:
                ra = ratio(best_any[1], mine_s)
                sec.append(f"Fastest row overall: {best_any[0]} ({fmt_time(best_any[1])}, {caveat(best_any[0], wl)})"
                           + (f": {verdict(ra)}" if ra is not None else "") + ".")
        elif prow:
            sec.append("Fastest peer: none (every peer row failed).")
        else:
            sec.append("No peer rows for this workload.")
        sec.append("")
        sections.append(sec)
        summary.append((title + (" (ours stale)" if tag else ""), mine_s, best[0] if best else None,
                        best[1] if best else None, ratio(best[1], mine_s) if best else None))
    return sections, summary


def _suites(args):
    return {t.strip() for t in getattr(args, "suites", "optics,restore,superres").split(",") if t.strip()}


def build(ours, peers, peer_meta, since, args, ours_restore=None, ours_superres=None,
          ours_tomography=None):
    ours_restore = ours_restore or {}
    ours_tomography = ours_tomography or {}
    ours_superres = ours_superres or {}
    out = []
    now = dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    try:
        load = " / ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        load = "?"
    out.append("# aperture vs Python peers")
    out.append("")
    out.append(f"Generated {now} on {platform.node() or '?'} ({os.cpu_count()} CPUs, "
               f"load average {load} at report time). Medians; ratio = peer median / our median "
               "(above 1: we are faster). Quote ratios, not absolute times.")
    out.append("")
    groups = [g for g, suite in ((args.group, "optics"), (args.restore_group, "restore"))
              if suite in _suites(args)]
    if "superres" in _suites(args):
        groups += [g.strip() for g in getattr(args, "superres_groups", "").split(",") if g.strip()]
    if "tomography" in _suites(args):
        groups.append(getattr(args, "tomography_group", "tomography"))
    out.append(f"- ours: criterion groups {', '.join('`' + g + '`' for g in groups) or '(none)'} "
               f"in `{args.criterion_dir}`")
    when = lambda p: dt.datetime.fromtimestamp(os.path.getmtime(p)).strftime("%Y-%m-%d %H:%M")  # noqa: E731
    out.append(f"- peers: {', '.join('`' + p + '` (written ' + when(p) + ')' for p in args.peers) or '(none)'}")
    for m in peer_meta:
        if m.startswith(("python", "cpus", "loadavg", "prysm", "poppy", "hcipy", "pyfftw", "scikit-image", "numpy")):
            out.append(f"  - {m}")
    stale = [f"{g}/{f}" for g, res in ((args.group, ours), (args.restore_group, ours_restore))
             for f, (_, mt, _) in res.items() if since is not None and mt < since]
    stale += [full for f, (_, mt, full) in ours_superres.items() if since is not None and mt < since]
    if stale:
        out.append(f"- **stale** (not re-measured in this session): {', '.join('`' + s + '`' for s in sorted(stale))}")
    out.append("")

    suites = _suites(args)
    have_optics = "optics" in suites and (bool(ours) or any(w[2] in peers for w in WORKLOADS))
    have_restore = "restore" in suites and (bool(ours_restore)
                                            or any(w[2] in peers for w in RESTORE_WORKLOADS))
    have_superres = "superres" in suites and (bool(ours_superres)
                                              or any(w[2] in peers for w in SUPERRES_WORKLOADS))
    sections, summary = [], []
    if have_optics:
        s, m = workload_sections(WORKLOADS, ours, peers, since, {
            "w1_psf512": [("w1_psf512_general", "general complex-pupil path (ratio to our fast path)"),
                          ("w1_psf512_f32", "single-precision FFTs, f64 sums and output (ratio to our f64 row)")],
            "w2_through_focus_41x256": [
                ("w2_through_focus_41x256_f32",
                 "single-precision FFTs, f64 sums and output (ratio to our f64 row)")]})
        sections += s
        summary += m
    if have_restore:
        s, m = workload_sections(RESTORE_WORKLOADS, ours_restore, peers, since, RESTORE_EXTRA)
        sections += s
        summary += m
    if have_superres:
        s, m = workload_sections(SUPERRES_WORKLOADS, ours_superres, peers, since, SUPERRES_EXTRA)
        sections += s
        summary += m
    have_tomography = "tomography" in suites and (bool(ours_tomography)
                                                  or any(w[2] in peers for w in TOMOGRAPHY_WORKLOADS))
    if have_tomography:
        s, m = workload_sections(TOMOGRAPHY_WORKLOADS, ours_tomography, peers, since, {})
        sections += s
        summary += m

    out.append("## Summary")
    out.append("")
    out.append("| workload | aperture | fastest peer | peer median | peer / ours |")
    out.append("|---|---:|---|---:|---:|")
    for title, mine_s, lib, ps, r in summary:
        out.append(f"| {title} | {fmt_time(mine_s)} | {lib or '—'} | {fmt_time(ps)} | {fmt_ratio(r)} |")
    out.append("")

    if have_restore:
        out.append("## Restoration targets (issue 3 §8)")
        out.append("")
        out.append("| workload | ours | against | peer / ours | target | met |")
        out.append("|---|---|---|---:|---:|---|")
        for fn, wl, lib, target in RESTORE_TARGETS:
            mine = ours_restore.get(fn, (None,))[0]
            peer = peers.get(wl, {}).get(lib, (None, ""))[0]
            r = ratio(peer, mine)
            met = "—" if r is None else ("yes" if r >= target else "**no**")
            out.append(f"| {wl} | `{fn}` | {lib} | {fmt_ratio(r)} | ≥ {target:g}× | {met} |")
        out.append("")
        out.append("Like for like: `wiener_2048` against `scikit-image-flatreg`, `numpy-flat` and "
                   "`scipy.fft-w2-flat` (all the filter H*/(|H|²+K), K = 1e-3, periodic); "
                   "`scikit-image` there is skimage's default call, whose Laplacian regulariser makes it "
                   "a different filter of the same cost. `wiener_prior_2048` (fitted power-law prior) has no "
                   "Python counterpart. `rl50_1024`: `numpy-periodic` is our algorithm (periodic, 4 real FFTs "
                   "per iteration); scikit-image convolves with zero-padded edges and re-transforms the PSF in "
                   "every convolution. `layers16_1024`: both sides do zero-padded linear convolutions "
                   "(`fft_convolve_same` vs `scipy.signal.fftconvolve`).")
        out.append("")

    if have_superres:
        out.append("## Superresolution targets (issue 4 §6)")
        out.append("")
        out.append("| workload | ours | against | peer / ours | target | met |")
        out.append("|---|---|---|---:|---:|---|")
        for fn, wl, lib, target in SUPERRES_TARGETS:
            mine = ours_superres.get(fn, (None,))[0]
            peer = peers.get(wl, {}).get(lib, (None, ""))[0]
            r = ratio(peer, mine)
            met = "—" if r is None else ("yes" if r >= target else "**no**")
            out.append(f"| {wl} | `{fn}` | {lib} | {fmt_ratio(r)} | ≥ {target:g}× | {met} |")
        out.append("")
        out.append("S1: scikit-image's `phase_cross_correlation(upsample_factor=100, normalization='phase')` "
                   "is called once per frame (it transforms the reference every time; ours transforms it "
                   "once per batch) and refines over a 1.5 px window at 1/100 px in one matrix-DFT stage; "
                   "ours refines in two stages (1/10 px over ±0.75 px, then 1/100 px over ±0.075 px) to the "
                   "same grid. Its FFTs run on one thread, so the one-thread row is the per-core comparison "
                   "(target ≥ 1× there is ours, not the issue's). S2: both sides run the same operator "
                   "(blur, shift and box pixel as one transfer function per frame, decimation as a fold of "
                   "the fine spectrum) and the same 30 CG iterations; ours uses real FFTs and shares the y "
                   "fold between frames of equal dy, numpy uses complex fft2 with the per-frame transfer "
                   "functions precomputed. The issue's target is ≥ 3× the numpy CG; the scipy.fft row "
                   "(2 workers) is held to the same bar. S3: numpy and scipy call LAPACK gesdd "
                   "through OpenBLAS (threads as the library sets them); ours is faer's thin SVD.")
        out.append("")

    if have_tomography:
        out.append("## Tomography targets")
        out.append("")
        out.append("| workload | ours | against | peer / ours | target | met |")
        out.append("|---|---|---|---:|---:|---|")
        for fn, wl, lib, target in TOMOGRAPHY_TARGETS:
            mine = ours_tomography.get(fn, (None,))[0]
            peer = peers.get(wl, {}).get(lib, (None, ""))[0]
            r = ratio(peer, mine)
            met = "—" if r is None else ("yes" if r >= target else "**no**")
            out.append(f"| {wl} | `{fn}` | {lib} | {fmt_ratio(r)} | ≥ {target:g}× | {met} |")
        out.append("")
        out.append("scikit-image runs on one thread; ours uses every rayon thread. Both sides compute "
                   "the same numbers (the tomography crate's fixture tests match them to 1e-12).")
        out.append("")

    if have_optics:
        # FFT floor: how close W2 (and W3, same FFTs) get to the cost of their FFTs alone.
        floor = ours.get("w2_fft_floor", (None,))[0]
        f512 = ours.get("w4_fft2_512", (None,))[0]
        out.append("## FFT floor (ours)")
        out.append("")
        out.append(f"`w2_fft_floor` (the row FFTs W2 actually runs, alone: per plane 256 + 512 rows of the pruned "
                   f"PSF transform and 256 + 257 rows of the packed real MTF transform, all of length 512): {fmt_time(floor)}; "
                   f"{FFTS_PER_STACK} full 512² complex FFTs (2 per plane, no pruning or real-input savings) "
                   f"= {FFTS_PER_STACK} × `w4_fft2_512`: {fmt_time(f512 * FFTS_PER_STACK if f512 else None)}.")
        out.append("")
        out.append(f"| stack | median | / `w2_fft_floor` | / ({FFTS_PER_STACK} × `w4_fft2_512`) |")
        out.append("|---|---:|---:|---:|")
        for fn in ("w2_through_focus_41x256", "w2_through_focus_41x256_f32", "w3_cubic_mtf_41x256"):
            v = ours.get(fn, (None,))[0]
            out.append(f"| `{fn}` | {fmt_time(v)} | {fmt_ratio(ratio(v, floor))} | "
                       f"{fmt_ratio(ratio(v, f512 * FFTS_PER_STACK if f512 else None))} |")
        out.append("")
        out.append("A ratio near 1 means the stack costs little more than its FFTs; the gap is pupil "
                   "evaluation, the phase-sampling check, |·|², transposes (the floor has none) and MTF scaling.")
        out.append("")

    if have_optics:
        out.extend(f32_targets(ours, peers))
    if have_optics or have_restore:
        out.extend(python_overhead(ours if have_optics else {},
                                   ours_restore if have_restore else {}, peers))

    for sec in sections:
        out.extend(sec)

    known = {w[1] for w in WORKLOADS} | {"w1_psf512_general", "w2_fft_floor",
                                         "w1_psf512_f32", "w2_through_focus_41x256_f32"}
    known_r = {w[1] for w in RESTORE_WORKLOADS} | {e[0] for v in RESTORE_EXTRA.values() for e in v}
    extra = sorted([f"{args.group}/{f}" for f in set(ours) - known]
                   + [f"{args.restore_group}/{f}" for f in set(ours_restore) - known_r])
    if extra:
        out.append("## Other benchmarks in the groups")
        out.append("")
        out.append("| benchmark | median |")
        out.append("|---|---:|")
        for full in extra:
            g, f = full.split("/", 1)
            v = (ours if g == args.group else ours_restore)[f][0]
            out.append(f"| `{full}` | {fmt_time(v)} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def main(argv=None):
    res = os.path.join(REPO, "bench-results")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--criterion-dir", default=criterion_home(),
                    help="criterion output directory (default: $CRITERION_HOME, "
                         "$CARGO_TARGET_DIR/criterion or <repo>/target/criterion)")
    ap.add_argument("--group", default="optics", help="criterion group name (default: optics)")
    ap.add_argument("--restore-group", default="restore",
                    help="criterion group of the restoration benches (default: restore)")
    ap.add_argument("--superres-groups", default="registration,superres,tsvd",
                    help="criterion groups of the superresolution benches "
                         "(default: registration,superres,tsvd)")
    ap.add_argument("--tomography-group", default="tomography",
                    help="criterion group of the tomography benches (default: tomography)")
    ap.add_argument("--suites", default="optics,restore,superres",
                    help="comma-separated suites to report: optics, restore, superres (default: all; "
                         "a suite with no results on either side is left out anyway)")
    ap.add_argument("--peers", action="append", default=None,
                    help="peer CSV (repeatable; later files override earlier rows). "
                         "Default: bench-results/peers.csv, else bench-results/bench.csv")
    ap.add_argument("--out", default=os.path.join(res, "compare.md"),
                    help="Markdown output (default: bench-results/compare.md; '-' for none)")
    ap.add_argument("--since", type=float, default=None,
                    help="Unix time the session started; our results older than this are flagged stale")
    args = ap.parse_args(argv)

    if args.peers is None:
        cands = [os.path.join(res, "peers.csv"), os.path.join(res, "bench.csv")]
        args.peers = [c for c in cands if os.path.exists(c)][:1]
    missing = [p for p in args.peers if not os.path.exists(p)]
    if missing:
        ap.error(f"peer CSV not found: {', '.join(missing)}")

    suites = {t.strip() for t in args.suites.split(",") if t.strip()}
    if not suites <= {"optics", "restore", "superres", "tomography"}:
        ap.error("--suites takes optics, restore, superres and/or tomography")
    ours = read_ours(args.criterion_dir, args.group) if "optics" in suites else {}
    ours_restore = read_ours(args.criterion_dir, args.restore_group) if "restore" in suites else {}
    ours_superres = {}
    if "superres" in suites:
        for grp in args.superres_groups.split(","):
            ours_superres.update(read_ours(args.criterion_dir, grp.strip()))
    ours_tomography = (read_ours(args.criterion_dir, args.tomography_group)
                       if "tomography" in suites else {})
    peers, meta = read_peers(args.peers)
    if not ours and not ours_restore and not ours_superres and not ours_tomography:
        print(f"compare: no criterion results for groups '{args.group}', '{args.restore_group}' "
              f"or '{args.superres_groups}' under {args.criterion_dir}", file=sys.stderr)
    if not peers:
        print("compare: no peer rows", file=sys.stderr)
    if not ours and not ours_restore and not ours_superres and not ours_tomography and not peers:
        return 1

    report = build(ours, peers, meta, args.since, args, ours_restore, ours_superres, ours_tomography)
    sys.stdout.write(report)
    if args.out and args.out != "-":
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            f.write(report)
        print(f"\n(written to {args.out})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
