"""Export the spectral tables embedded in aperture-cassi (run once; the output is committed).

Usage: python export_spectra.py OUT_DIR   (needs the colour-science package from PyPI)

Writes, on 380-780 nm at 5 nm steps (81 rows):
  cie1931_2deg_5nm.csv  wavelength_nm,x_bar,y_bar,z_bar
      CIE 1931 2-degree standard observer colour-matching functions
      (CIE 015:2018 / CIE S 014-1); colour-science's 1 nm table sampled every 5 nm.
  d65_5nm.csv           wavelength_nm,d65
      CIE standard illuminant D65 relative spectral power (ISO 11664-2 / CIE S 014-2), 100 at 560 nm.
  colorchecker_ohta_5nm.csv  wavelength_nm,<24 patch names>
      reflectances of the 24 ColorChecker patches measured by N. Ohta
      (as distributed in colour-science as "ColorChecker N Ohta"), patch order 1 (dark skin) .. 24 (black).
"""
import sys, os
import numpy as np
import colour

out = sys.argv[1]
wl = np.arange(380, 781, 5)
shape = colour.SpectralShape(380, 780, 5)

cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
with open(os.path.join(out, "cie1931_2deg_5nm.csv"), "w") as f:
    f.write("wavelength_nm,x_bar,y_bar,z_bar\n")
    for w in wl:
        x, y, z = cmfs[w]
        f.write(f"{w},{x:.8g},{y:.8g},{z:.8g}\n")

d65 = colour.SDS_ILLUMINANTS["D65"]
with open(os.path.join(out, "d65_5nm.csv"), "w") as f:
    f.write("wavelength_nm,d65\n")
    for w in wl:
        f.write(f"{w},{float(d65[w]):.8g}\n")

cc = colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"]
names = list(cc.keys())
assert len(names) == 24
with open(os.path.join(out, "colorchecker_ohta_5nm.csv"), "w") as f:
    f.write("wavelength_nm," + ",".join(n.replace(",", " ") for n in names) + "\n")
    for w in wl:
        f.write(f"{w}," + ",".join(f"{float(cc[n][w]):.6g}" for n in names) + "\n")
print("colour-science", colour.__version__)
