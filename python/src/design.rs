//! `aperture.Design`: a design file, parsed and validated by the same code
//! as `aperture validate` (every problem at once, each with its key, line,
//! value and accepted range, and "did you mean" for a misspelt key).
//!
//! A design keeps the TOML text it was read from, so `to_toml()` returns
//! the file as written and `with_(**changes)` edits the text's table and
//! validates the result again. A text with a `[multiaperture]` section is a
//! lenslet-array design (`kind == "multiaperture"`), any other an imaging
//! design (`kind == "imaging"`).

use crate::errors::{invalid, Failure};
use crate::toml_py::{py_to_toml, toml_to_py};
use aperture_io::design::Design as Imaging;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_io::IoError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::{Path, PathBuf};

/// What a design text holds once validated.
#[derive(Debug, Clone)]
pub enum Parsed {
    /// An imaging design (`[optics]`, `[pupil]`, …).
    Imaging(Box<Imaging>),
    /// A lenslet array (`[multiaperture]`).
    Multiaperture(Box<MultiapertureDesign>),
}

/// A validated design: its TOML text, the folder its `file = …` references
/// are relative to, and the parsed system.
#[pyclass(frozen, module = "aperture", name = "Design")]
#[derive(Debug, Clone)]
pub struct PyDesign {
    text: String,
    base: PathBuf,
    label: String,
    pub parsed: Parsed,
}

impl PyDesign {
    /// Parses and validates `text`; `label` names it in messages (the path,
    /// or "design text"), `name` is the default design name.
    pub fn parse(text: String, base: PathBuf, label: String, name: &str) -> Result<Self, Failure> {
        let design_error = |problems| {
            Failure::from(IoError::Design {
                path: label.clone(),
                problems,
            })
        };
        let parsed = if aperture_io::design::any::is_multiaperture(&text) {
            let d = aperture_io::multiaperture::parse(&text, name).map_err(design_error)?;
            Parsed::Multiaperture(Box::new(d))
        } else {
            let d = aperture_io::design::parse(&text, &base, name).map_err(design_error)?;
            // `aperture validate` checks the phase sampling at focus too
            aperture::psf::check_system_sampling(&d.system, 0.0)
                .map_err(|e| Failure::Value(format!("{label}: {e}")))?;
            Parsed::Imaging(Box::new(d))
        };
        Ok(PyDesign {
            text,
            base,
            label,
            parsed,
        })
    }

    fn read(path: &Path) -> Result<Self, Failure> {
        let (text, base, stem) = aperture_io::design::read_text(path)?;
        Self::parse(text, base, path.display().to_string(), &stem)
    }

    /// The imaging design, or a `ValueError` naming `what` needs one.
    pub fn imaging(&self, what: &str) -> Result<&Imaging, Failure> {
        match &self.parsed {
            Parsed::Imaging(d) => Ok(d),
            Parsed::Multiaperture(d) => Err(invalid(
                "design",
                format!("the multiaperture design '{}'", d.name),
                &format!("{what} needs an imaging design ([optics] and [pupil]); use aperture.multiaperture for lenslet arrays"),
            )),
        }
    }

    /// The lenslet-array design, or a `ValueError` naming `what` needs one.
    pub fn multiaperture(&self, what: &str) -> Result<&MultiapertureDesign, Failure> {
        match &self.parsed {
            Parsed::Multiaperture(d) => Ok(d),
            Parsed::Imaging(d) => Err(invalid(
                "design",
                format!("the imaging design '{}'", d.name),
                &format!("{what} needs a multiaperture design (a [multiaperture] section)"),
            )),
        }
    }

    fn table(&self) -> Result<toml::Table, Failure> {
        self.text
            .parse::<toml::Table>()
            .map_err(|e| Failure::Runtime(format!("{}: {e}", self.label)))
    }

    fn name(&self) -> &str {
        match &self.parsed {
            Parsed::Imaging(d) => &d.name,
            Parsed::Multiaperture(d) => &d.name,
        }
    }
}

/// Sets `key` in `table` by the one rule of [`aperture_io::design::edit`].
fn set_key(table: &mut toml::Table, key: &str, value: Option<toml::Value>) -> Result<(), Failure> {
    aperture_io::design::edit::set_key(table, key, value).map_err(|e| {
        let fix = e.fix.replace(
            "e.g. optics.f_number or sampling.pupil_samples",
            "e.g. with_(**{\"optics.f_number\": 2.8}) or with_(sampling={\"pupil_samples\": 512})",
        );
        invalid(&e.key, e.problem, &fix)
    })
}

#[pymethods]
impl PyDesign {
    /// Design.from_toml(source) -> Design
    ///
    /// Reads a design from a file path (str or os.PathLike) or from TOML
    /// text, and validates it exactly as `aperture validate` does: every
    /// problem of the file is listed in one ValueError, each with its line,
    /// key, value, accepted range and, for a misspelt key, the closest known
    /// key. Files named inside the design (`file = "mask.png"`) are relative
    /// to the design file's folder (to the working folder for text).
    ///
    /// Example:
    ///     >>> d = aperture.Design.from_toml("examples/clear_f2.toml")
    ///     >>> d.name, d.kind
    ///     ('clear_f2', 'imaging')
    #[staticmethod]
    fn from_toml(py: Python<'_>, source: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(s) = source.cast::<PyString>() {
            let s = s.to_string();
            let looks_like_text = s.contains('\n') || s.contains('=');
            if !looks_like_text || (!s.contains('\n') && Path::new(&s).is_file()) {
                if !Path::new(&s).is_file() {
                    return Err(invalid(
                        "source",
                        format!("'{s}'"),
                        "no such design file; give a path to a .toml file or the TOML text itself",
                    )
                    .into());
                }
                let path = PathBuf::from(s);
                return crate::errors::compute(py, move || Self::read(&path));
            }
            return crate::errors::compute(py, move || {
                Self::parse(s, PathBuf::from("."), "design text".into(), "design")
            });
        }
        let path: PathBuf = source.extract()?;
        crate::errors::compute(py, move || Self::read(&path))
    }

    /// Design.from_dict(d, name=None) -> Design
    ///
    /// A design from a dict laid out as the TOML file (sections as nested
    /// dicts, `[[pupil.phase]]` as a list of dicts), validated as
    /// `from_toml`.
    ///
    /// Example:
    ///     >>> aperture.Design.from_dict({"optics": {"wavelength_nm": 550,
    ///     ...     "focal_length_mm": 50, "f_number": 2}, "pupil": {"shape": "circle"}})
    #[staticmethod]
    #[pyo3(signature = (d, name=None))]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>, name: Option<String>) -> PyResult<Self> {
        let mut table = match py_to_toml(d.as_any(), "d")? {
            toml::Value::Table(t) => t,
            _ => return Err(invalid("d", "not a dict", "give a dict of sections").into()),
        };
        if let Some(n) = name {
            table.insert("name".into(), toml::Value::String(n));
        }
        let text =
            toml::to_string(&table).map_err(|e| invalid("d", e, "give TOML-compatible values"))?;
        crate::errors::compute(py, move || {
            Self::parse(text, PathBuf::from("."), "design dict".into(), "design")
        })
    }

    /// design.to_toml() -> str
    ///
    /// The design's TOML text (the file as written, comments included, for
    /// a design read from a file).
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    /// design.to_dict() -> dict
    ///
    /// The design's TOML as nested dicts (the input of `Design.from_dict`).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        toml_to_py(py, &toml::Value::Table(self.table()?))
    }

    /// design.with_(**changes) -> Design
    ///
    /// A new design with keys changed and validated again; this design is
    /// unchanged. A key is a name found in one section (`f_number=2.8`), a
    /// dotted key (`**{"optics.f_number": 2.8}`) or a section given as a
    /// dict, merged into it (`sampling={"pupil_samples": 512}`); `None`
    /// removes a key. `name[K]` indexes a list from 0
    /// (`**{"pupil.phase[0].alpha_waves": 10}`: the first phase term's).
    ///
    /// Example:
    ///     >>> slow = d.with_(f_number=2.8)
    #[pyo3(signature = (**changes))]
    fn with_(&self, py: Python<'_>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut table = self.table()?;
        if let Some(changes) = changes {
            for (k, v) in changes.iter() {
                let key: String = k.extract()?;
                let value = if v.is_none() {
                    None
                } else {
                    Some(py_to_toml(&v, &key)?)
                };
                set_key(&mut table, &key, value)?;
            }
        }
        let text = toml::to_string(&table)
            .map_err(|e| invalid("changes", e, "give TOML-compatible values"))?;
        let (base, name) = (self.base.clone(), self.name().to_string());
        let label = format!("{} changed by with_() (lines of to_toml())", self.label);
        crate::errors::compute(py, move || Self::parse(text, base, label, &name))
    }

    /// The design's name (its `name` key, or the file's stem).
    #[getter(name)]
    fn py_name(&self) -> String {
        self.name().to_string()
    }

    /// "imaging" or "multiaperture".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.parsed {
            Parsed::Imaging(_) => "imaging",
            Parsed::Multiaperture(_) => "multiaperture",
        }
    }

    fn __repr__(&self) -> String {
        match &self.parsed {
            Parsed::Imaging(d) => {
                let s = &d.system;
                format!(
                    "Design('{}': f/{}, focal length {} mm, {} nm, {} pupil, {} samples, Q = {})",
                    d.name,
                    s.f_number,
                    s.focal_length_m * 1e3,
                    s.spectrum.reference_m * 1e9,
                    s.pupil.aperture.name(),
                    s.sampling.pupil_samples,
                    s.sampling.padding
                )
            }
            Parsed::Multiaperture(d) => format!(
                "Design('{}': multiaperture, {} × {} lenslets)",
                d.name,
                d.system.apertures_per_axis(),
                d.system.apertures_per_axis()
            ),
        }
    }
}
