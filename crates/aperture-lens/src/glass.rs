//! Optical glasses: the catalogue dispersion formulas and a built-in table.
//!
//! Two formulas, both with the vacuum wavelength λ in µm:
//! - Sellmeier (Schott's current catalogue): `n² − 1 = Σᵢ Bᵢλ²/(λ² − Cᵢ)`, i = 1..3.
//! - Schott power series (older Schott, Hikari and Hoya catalogues):
//!   `n² = A0 + A1λ² + A2λ⁻² + A3λ⁻⁴ + A4λ⁻⁶ + A5λ⁻⁸`.
//!
//! The indices are relative to air, as the catalogues give them; the lens
//! crate takes air as n = 1 exactly. Each formula carries the wavelength range
//! over which its catalogue fitted it; outside it the index is extrapolated
//! and [`Material::index`] reports a warning.

use crate::error::{LensError, LensWarning};

/// A dispersion formula with its coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dispersion {
    /// `n² − 1 = Σ Bᵢλ²/(λ² − Cᵢ)`, λ in µm, `C` in µm².
    Sellmeier {
        /// B1, B2, B3.
        b: [f64; 3],
        /// C1, C2, C3 in µm².
        c_um2: [f64; 3],
    },
    /// `n² = A0 + A1λ² + A2λ⁻² + A3λ⁻⁴ + A4λ⁻⁶ + A5λ⁻⁸`, λ in µm.
    SchottPower {
        /// A0 … A5.
        a: [f64; 6],
    },
}

impl Dispersion {
    /// The index at the vacuum wavelength `wavelength_um` (µm).
    pub fn index(&self, wavelength_um: f64) -> f64 {
        let l2 = wavelength_um * wavelength_um;
        let n2 = match self {
            Dispersion::Sellmeier { b, c_um2 } => {
                1.0 + (0..3).map(|i| b[i] * l2 / (l2 - c_um2[i])).sum::<f64>()
            }
            Dispersion::SchottPower { a } => {
                let inv = 1.0 / l2;
                a[0] + a[1] * l2 + inv * (a[2] + inv * (a[3] + inv * (a[4] + inv * a[5])))
            }
        };
        n2.max(0.0).sqrt()
    }
}

/// A named glass of the built-in table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Glass {
    /// Catalogue name (with the maker's suffix where two makers share a name).
    pub name: &'static str,
    /// Its dispersion formula.
    pub dispersion: Dispersion,
    /// Wavelength range of the formula's fit, nm.
    pub range_nm: (f64, f64),
}

const fn sellmeier(
    name: &'static str,
    b: [f64; 3],
    c_um2: [f64; 3],
    range_nm: (f64, f64),
) -> Glass {
    Glass {
        name,
        dispersion: Dispersion::Sellmeier { b, c_um2 },
        range_nm,
    }
}

const fn power(name: &'static str, a: [f64; 6], range_nm: (f64, f64)) -> Glass {
    Glass {
        name,
        dispersion: Dispersion::SchottPower { a },
        range_nm,
    }
}

/// The built-in glass table. Coefficients from the Schott (2017), Hikari and
/// Hoya catalogues; the ranges are those of the catalogues' index data.
pub const GLASSES: &[Glass] = &[
    sellmeier(
        "N-BK7",
        [1.03961212, 0.231792344, 1.01046945],
        [0.00600069867, 0.0200179144, 103.560653],
        (300.0, 2500.0),
    ),
    sellmeier(
        "N-LAK9",
        [1.46231905, 0.344399589, 1.15508372],
        [0.00724270156, 0.0243353131, 85.4686868],
        (310.0, 2500.0),
    ),
    sellmeier(
        "N-SF5",
        [1.52481889, 0.187085527, 1.42729015],
        [0.011254756, 0.0588995392, 129.141675],
        (370.0, 2500.0),
    ),
    sellmeier(
        "F2",
        [1.34533359, 0.209073176, 0.937357162],
        [0.00997743871, 0.0470450767, 111.886764],
        (320.0, 2500.0),
    ),
    sellmeier(
        "N-SF11",
        [1.73759695, 0.313747346, 1.89878101],
        [0.013188707, 0.0623068142, 155.23629],
        (370.0, 2500.0),
    ),
    sellmeier(
        "N-SK16",
        [1.34317774, 0.241144399, 0.994317969],
        [0.00704687339, 0.0229005, 92.7508526],
        (310.0, 2500.0),
    ),
    power(
        "SK16-HIKARI",
        [
            2.592001,
            -0.01540969,
            0.0102268,
            0.001581559,
            -0.0001877149,
            1.012515e-05,
        ],
        (365.0, 1014.0),
    ),
    power(
        "LAC9-HOYA",
        [
            2.8081523,
            -0.014167885,
            0.017693707,
            0.00076788759,
            -7.4886174e-05,
            4.7044756e-06,
        ],
        (365.0, 1014.0),
    ),
];

/// The glass of the table with this name (case-insensitive).
pub fn glass(name: &str) -> Option<&'static Glass> {
    GLASSES.iter().find(|g| g.name.eq_ignore_ascii_case(name))
}

/// The names of the built-in glasses, comma separated (for error messages).
pub fn known_glasses() -> String {
    GLASSES
        .iter()
        .map(|g| g.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The medium that follows a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    /// Air, n = 1.
    Air,
    /// A constant index (no dispersion).
    Index(f64),
    /// A glass of the table.
    Glass(&'static Glass),
}

impl Material {
    /// Parses a material name: `"air"` or a glass of the table.
    ///
    /// # Errors
    /// [`LensError::UnknownGlass`] listing the known glasses.
    pub fn named(name: &str, surface: usize) -> Result<Material, LensError> {
        if name.eq_ignore_ascii_case("air") {
            return Ok(Material::Air);
        }
        glass(name)
            .map(Material::Glass)
            .ok_or_else(|| LensError::UnknownGlass {
                name: name.to_string(),
                surface,
                known: known_glasses(),
            })
    }

    /// The index at `wavelength_nm`, with a warning when the wavelength is
    /// outside the range of the glass's formula.
    pub fn index(&self, wavelength_nm: f64) -> (f64, Option<LensWarning>) {
        match self {
            Material::Air => (1.0, None),
            Material::Index(n) => (*n, None),
            Material::Glass(g) => {
                let warn = (wavelength_nm < g.range_nm.0 || wavelength_nm > g.range_nm.1)
                    .then_some(LensWarning::WavelengthOutsideRange {
                        glass: g.name,
                        wavelength_nm,
                        range_nm: g.range_nm,
                    });
                (g.dispersion.index(wavelength_nm * 1e-3), warn)
            }
        }
    }

    /// True for anything but air.
    pub fn is_glass(&self) -> bool {
        !matches!(self, Material::Air)
    }

    /// The name to print.
    pub fn name(&self) -> String {
        match self {
            Material::Air => "air".into(),
            Material::Index(n) => format!("index {n}"),
            Material::Glass(g) => g.name.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The catalogue's nd (587.5618 nm, helium d line), given to 6 decimals.
    #[test]
    fn nd_of_the_schott_glasses_matches_the_catalogue() {
        for (name, nd) in [
            ("N-BK7", 1.516800),
            ("N-LAK9", 1.691002),
            ("N-SF5", 1.672707),
            ("F2", 1.620040),
            ("N-SF11", 1.784720),
        ] {
            let (n, w) = Material::named(name, 1).unwrap().index(587.5618);
            assert!(w.is_none());
            assert!((n - nd).abs() < 1e-6, "{name}: {n} vs {nd}");
        }
    }

    #[test]
    fn power_series_glasses_have_their_catalogue_nd() {
        // Hikari SK16: nd 1.62041; Hoya LAC9: nd 1.69100 (catalogue, 5 decimals)
        for (name, nd) in [("SK16-HIKARI", 1.62041), ("LAC9-HOYA", 1.69100)] {
            let (n, _) = Material::named(name, 1).unwrap().index(587.5618);
            assert!((n - nd).abs() < 2e-5, "{name}: {n} vs {nd}");
        }
    }

    #[test]
    fn unknown_glass_lists_the_known_ones() {
        let e = Material::named("BK7X", 3).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("BK7X") && msg.contains("surface 3"));
        for g in GLASSES {
            assert!(msg.contains(g.name));
        }
    }

    #[test]
    fn outside_the_range_is_a_warning_not_an_error() {
        let (n, w) = Material::named("LAC9-HOYA", 1).unwrap().index(1550.0);
        assert!(n.is_finite() && n > 1.0);
        assert!(matches!(
            w,
            Some(LensWarning::WavelengthOutsideRange { .. })
        ));
    }
}
