//! The Python module `rocketsim` (its compiled half, `rocketsim._rocketsim`).
//!
//! A thin layer over rocketsim-core's public API: it converts arguments, releases the GIL
//! while a flight runs, and turns results into numpy arrays. The pure-Python half in
//! `python/rocketsim/` adds broadcasting and documentation.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rocketsim_core::campaign::{Campaign as CoreCampaign, PAPER_CAMPAIGN, parse_dispersions};
use rocketsim_core::env::environment::gravity_ned;
use rocketsim_core::env::{Atmosphere, Geodetic, GravityModel};
use rocketsim_core::model::network::{FaultDecl, parse_fault};
use rocketsim_core::record::{Outcome, Sample};
use rocketsim_core::{Error, Fidelity, InputErrors, Override, RunOptions, Source};

mod flight_software;

create_exception!(
    rocketsim,
    InputError,
    PyValueError,
    "A vehicle file, table, override or argument was refused; the message names the file, line and key."
);
create_exception!(
    rocketsim,
    SimulationError,
    PyException,
    "A run could not be carried out (for example an output directory that cannot be written)."
);

create_exception!(
    rocketsim,
    FlightStopped,
    PyRuntimeError,
    "A guard or a failure stopped the flight (the message says when, which body and why); stepping it further raises this again. `Simulation.outcome` and `stopped_by` say the same."
);

fn outcome_text(o: &Outcome) -> String {
    match o {
        Outcome::Completed => "completed".into(),
        Outcome::Stopped(m) => m.clone(),
    }
}

/// FlightStopped if a guard or a failure stopped this flight.
fn stopped_err(f: &rocketsim_core::Flight) -> PyResult<()> {
    match &f.outcome {
        Outcome::Stopped(m) => Err(FlightStopped::new_err(format!(
            "the flight stopped ({}): {m}",
            f.stopped_by.as_deref().unwrap_or("error")
        ))),
        Outcome::Completed => Ok(()),
    }
}

fn input_err(e: InputErrors) -> PyErr {
    // A file that is not there is both an InputError and a FileNotFoundError.
    if e.0.iter().any(|x| x.message.starts_with("file not found")) {
        let text = e.to_string();
        return Python::attach(|py| {
            match py
                .import("rocketsim")
                .and_then(|m| m.getattr("InputFileNotFoundError"))
                .and_then(|c| c.call1((text.clone(),)))
            {
                Ok(err) => PyErr::from_value(err),
                Err(_) => InputError::new_err(text),
            }
        });
    }
    InputError::new_err(e.to_string())
}

fn core_err(e: Error) -> PyErr {
    match e {
        Error::Input(e) => input_err(e),
        other => SimulationError::new_err(other.to_string()),
    }
}

/// A declared vehicle, validated and ready to fly.
#[pyclass(module = "rocketsim", frozen)]
struct Vehicle {
    inner: Arc<rocketsim_core::Vehicle>,
    /// The vehicle file made absolute when it was loaded (None: the embedded vehicle), so a
    /// process with another working directory can load it again.
    path: Option<std::path::PathBuf>,
}

/// A TOML value as Python has it (the inverse of `toml_value`).
fn py_value<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| py_value(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        other => other.to_string().into_pyobject(py)?.into_any(),
    })
}

fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    // bool before int: Python's bool is a subclass of int.
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return items
            .iter()
            .map(|x| toml_value(key, x))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    if let Ok(x) = v.extract::<f64>() {
        // numpy scalars and other number-likes.
        return Ok(toml::Value::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "override {key}: a value must be a bool, int, float, str or a list of them (got {})",
        v.get_type().name()?
    )))
}

#[pymethods]
impl Vehicle {
    /// The embedded paper vehicle (two stages, four boosters, seven segments).
    #[staticmethod]
    fn default() -> PyResult<Self> {
        let v = rocketsim_core::Vehicle::paper().map_err(input_err)?;
        Ok(Self {
            inner: Arc::new(v),
            path: None,
        })
    }

    /// Loads and validates a vehicle file (TOML and the CSV tables it names).
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        let v = rocketsim_core::Vehicle::load(&path).map_err(input_err)?;
        Ok(Self {
            inner: Arc::new(v),
            path: std::path::absolute(&path).ok(),
        })
    }

    /// Loads and validates a vehicle from the text of a vehicle file (named ``<string>`` in
    /// error messages). The tables it names are read relative to ``base_dir`` (default: the
    /// current directory, taken now).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None))]
    fn from_toml(text: &str, base_dir: Option<std::path::PathBuf>) -> PyResult<Self> {
        let base = match base_dir {
            Some(d) => d,
            None => std::env::current_dir().map_err(|e| {
                PyOSError::new_err(format!("from_toml: the current directory: {e}"))
            })?,
        };
        let base = std::path::absolute(&base).unwrap_or(base);
        let v = rocketsim_core::Vehicle::from_toml(text, &base).map_err(input_err)?;
        Ok(Self {
            inner: Arc::new(v),
            path: None,
        })
    }

    /// A copy with declared values replaced, by dotted key: {"engines.core_1.thrust_scale": 0.98}
    /// (or a sequence of (key, value) pairs, applied in order). The copy is made from the
    /// vehicle file and tables as they were read for this vehicle: none is read again.
    fn with_overrides(&self, overrides: &Bound<'_, PyAny>) -> PyResult<Self> {
        let pairs: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = match overrides.cast::<PyDict>() {
            Ok(d) => d.iter().collect(),
            Err(_) => overrides
                .try_iter()
                .and_then(|it| {
                    it.map(|p| p.and_then(|p| p.extract()))
                        .collect::<PyResult<_>>()
                })
                .map_err(|_| {
                    PyTypeError::new_err(
                        "overrides must be a dict or a sequence of (key, value) pairs",
                    )
                })?,
        };
        let mut list = Vec::new();
        for (k, v) in pairs {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("override keys must be str"))?;
            let value = toml_value(&key, &v)?;
            list.push(Override::new(key, value));
        }
        let v = self.inner.with_overrides(&list).map_err(input_err)?;
        Ok(Self {
            inner: Arc::new(v),
            path: self.path.clone(),
        })
    }

    /// The vehicle file it was loaded from, as an absolute path; None for the embedded one.
    #[getter]
    fn source_path(&self) -> Option<String> {
        match &self.inner.source {
            Source::Embedded | Source::Text { .. } => None,
            Source::Dir { vehicle_file } => Some(
                self.path
                    .as_ref()
                    .unwrap_or(vehicle_file)
                    .to_string_lossy()
                    .into_owned(),
            ),
        }
    }

    /// The overrides applied to the file's values, in order: a list of (key, value) pairs.
    #[getter]
    fn overrides<'py>(&self, py: Python<'py>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        self.inner
            .overrides
            .iter()
            .map(|o| Ok((o.key.clone(), py_value(py, &o.value)?)))
            .collect()
    }

    /// Where it was read from, as a campaign's worker rebuilds it: None (embedded), the file's
    /// absolute path, or (text, base_dir) for a vehicle given as text.
    #[getter]
    fn _source<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.inner.source {
            Source::Text { text, base_dir } => Ok((text.as_ref(), base_dir.to_string_lossy())
                .into_pyobject(py)?
                .into_any()),
            _ => Ok(self.source_path().into_pyobject(py)?.into_any()),
        }
    }

    /// Pickles as its source and overrides: unpickling loads the file (or the text) again.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py
            .import("rocketsim.campaign")?
            .getattr("_vehicle_from_parts")?;
        let args = (self._source(py)?, self.overrides(py)?).into_pyobject(py)?;
        Ok((f, args))
    }

    /// The vehicle's declared name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Segment names.
    #[getter]
    fn segments(&self) -> Vec<String> {
        self.inner.segments.iter().map(|s| s.name.clone()).collect()
    }

    /// The published trajectory the vehicle declares to compare with (`[reference]`), or None:
    /// a dict with "source" (which rows, e.g. "paper Std"), "note" (str or None) and "points",
    /// a list of dicts with time_s, x_m, y_m, z_m, vx_m_s, vy_m_s, vz_m_s (launch frame).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(r) = &self.inner.reference else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("source", &r.source)?;
        d.set_item("note", r.note.as_deref())?;
        let points = PyList::empty(py);
        for p in &r.points {
            let row = PyDict::new(py);
            row.set_item("time_s", p.time_s)?;
            for (k, v) in ["x_m", "y_m", "z_m"].iter().zip(p.position_m.iter()) {
                row.set_item(*k, *v)?;
            }
            for (k, v) in ["vx_m_s", "vy_m_s", "vz_m_s"]
                .iter()
                .zip(p.velocity_m_s.iter())
            {
                row.set_item(*k, *v)?;
            }
            points.append(row)?;
        }
        d.set_item("points", points)?;
        Ok(Some(d))
    }

    /// The summary `rocketsim validate` prints.
    fn summary(&self) -> String {
        self.inner.summary()
    }

    /// Its flight software's interface as text (`rocketsim fsw --describe`): every message by
    /// its number on the wire, with its fields, units and ICD scaling. A socket peer numbers
    /// the messages by it; its FNV-1a hash is the handshake's.
    fn flight_software_interface(&self) -> String {
        rocketsim_core::fsw::Interface::of(&self.inner).describe(&self.inner)
    }

    /// Every declared value by the dotted key overrides take (`with_overrides`, campaign files,
    /// `rocketsim --set`, the FMU's `overrides`): a dict key → (value, unit or None), in the
    /// order `rocketsim keys` lists them.
    fn keys<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for k in self.inner.keys().map_err(input_err)? {
            d.set_item(&k.key, (py_value(py, &k.value)?, k.unit))?;
        }
        Ok(d)
    }

    /// One declared value by its dotted key: (value, unit or None). An unknown key raises
    /// InputError listing the valid names where it went wrong.
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &str,
    ) -> PyResult<(Bound<'py, PyAny>, Option<&'static str>)> {
        let k = self.inner.get(key).map_err(input_err)?;
        Ok((py_value(py, &k.value)?, k.unit))
    }

    /// The declaration as TOML text (overrides applied, defaults written out; tables named
    /// relative to the vehicle file's directory). Saved beside the tables, it loads as this
    /// vehicle.
    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml().map_err(input_err)
    }

    /// What `rocketsim validate` warns of: sequence events due after the run ends, faults
    /// with no flight computer to act on, a lift-off stack statically unstable. A list of str.
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings()
    }

    /// The lift-off stack's static margin, m (positive: the centre of pressure behind the
    /// centre of mass), at a few Mach numbers: a list of (mach, margin_m).
    fn static_margins(&self) -> Vec<(f64, f64)> {
        self.inner.static_margins()
    }

    fn __repr__(&self) -> String {
        format!(
            "<rocketsim.Vehicle {:?}: {} segments>",
            self.inner.name,
            self.inner.segments.len()
        )
    }
}

/// The record of one run; the arrays are those of one body (the vehicle proper by default).
#[pyclass(module = "rocketsim", frozen)]
struct Flight {
    inner: Arc<rocketsim_core::Flight>,
    body: usize,
    /// `columns`, built on first use (the record does not change).
    columns: std::sync::OnceLock<Py<PyDict>>,
}

impl Flight {
    fn new(inner: Arc<rocketsim_core::Flight>, body: usize) -> Self {
        Flight {
            inner,
            body,
            columns: std::sync::OnceLock::new(),
        }
    }

    fn samples(&self) -> Vec<&Sample> {
        self.inner.body_samples(self.body).collect()
    }

    fn column(&self, i: usize) -> Vec<f64> {
        self.samples().iter().map(|s| s.values()[i]).collect()
    }

    fn matrix<'py>(
        &self,
        py: Python<'py>,
        cols: [usize; 3],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self
            .samples()
            .iter()
            .map(|s| {
                let v = s.values();
                cols.iter().map(|&c| v[c]).collect()
            })
            .collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 3], false));
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn col(name: &str) -> usize {
        Sample::COLUMNS
            .iter()
            .position(|c| *c == name)
            .expect("column exists")
    }

    /// The state of this body at `t`, or the error that names the record's span.
    fn one_at(&self, t: f64) -> PyResult<Sample> {
        self.inner.at(self.body, t).ok_or_else(|| {
            let v = self.samples();
            let (lo, hi) = (
                v.first().map_or(f64::NAN, |s| s.time_s),
                v.last().map_or(f64::NAN, |s| s.time_s),
            );
            PyValueError::new_err(format!(
                "t = {t} s is outside the record of body {:?} ({lo} s to {hi} s)",
                self.inner.bodies[self.body]
            ))
        })
    }

    fn sample_dict<'py>(
        py: Python<'py>,
        s: &Sample,
        bodies: &[String],
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in Sample::COLUMNS.iter().zip(s.values()) {
            d.set_item(*name, v)?;
        }
        d.set_item("body", &bodies[s.body])?;
        Ok(d)
    }
}

#[pymethods]
impl Flight {
    /// Pickles as its whole record (exact, NaN kept) and the body it views: a Flight crosses
    /// to a process pool or a Dask worker and back.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py
            .import("rocketsim.campaign")?
            .getattr("_flight_from_state")?;
        let bytes = pyo3::types::PyBytes::new(py, &self.inner.to_bytes());
        let args = (bytes, self.body).into_pyobject(py)?;
        Ok((f, args))
    }

    /// A Flight is immutable: its copy (deep or not) shares the record.
    fn __copy__(&self) -> Self {
        Flight::new(self.inner.clone(), self.body)
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }

    /// Sample times, s from lift-off.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.column(0))
    }

    /// Position in the launch-inertial frame, N×3, m.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(py, [1, 2, 3])
    }

    /// Inertial velocity in the launch-inertial frame, N×3, m/s.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(py, [4, 5, 6])
    }

    /// Mass, kg.
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.column(Self::col("mass_kg")))
    }

    /// Launch-frame pitch, yaw, roll, N×3, degrees.
    #[getter]
    fn attitude<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(
            py,
            [
                Self::col("pitch_deg"),
                Self::col("yaw_deg"),
                Self::col("roll_deg"),
            ],
        )
    }

    /// Body rates relative to inertial space, body axes, N×3, rad/s.
    #[getter]
    fn rates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(
            py,
            [
                Self::col("p_rad_s"),
                Self::col("q_rad_s"),
                Self::col("r_rad_s"),
            ],
        )
    }

    /// Geodetic latitude (deg), longitude (deg), altitude (m), N×3.
    #[getter]
    fn geodetic<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.matrix(
            py,
            [
                Self::col("lat_deg"),
                Self::col("lon_deg"),
                Self::col("alt_m"),
            ],
        )
    }

    /// Every recorded column by name (the header of trajectory.csv), each a 1-D array.
    #[getter]
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if let Some(d) = self.columns.get() {
            return Ok(d.bind(py).clone());
        }
        // Every sample's values once, then one array per column; the arrays are read-only,
        // since every later call returns these same ones.
        let rows: Vec<_> = self.samples().iter().map(|s| s.values()).collect();
        let d = PyDict::new(py);
        for (i, name) in Sample::COLUMNS.iter().enumerate() {
            let arr = PyArray1::from_vec(py, rows.iter().map(|r| r[i]).collect());
            arr.getattr("flags")?.setattr("writeable", false)?;
            d.set_item(*name, arr)?;
        }
        Ok(self.columns.get_or_init(|| d.unbind()).bind(py).clone())
    }

    /// Events in the order they fired: (time_s, name, cause).
    #[getter]
    fn events(&self) -> Vec<(f64, String, String)> {
        self.inner
            .events
            .iter()
            .map(|e| (e.time_s, e.name.clone(), e.cause.clone()))
            .collect()
    }

    /// Ground impacts: dicts with body, time_s, lat_deg, lon_deg, speed_m_s.
    #[getter]
    fn impacts<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .impacts
            .iter()
            .map(|i| {
                let d = PyDict::new(py);
                d.set_item("body", &i.body)?;
                d.set_item("time_s", i.time_s)?;
                d.set_item("lat_deg", i.lat_deg)?;
                d.set_item("lon_deg", i.lon_deg)?;
                d.set_item("speed_m_s", i.speed_m_s)?;
                Ok(d)
            })
            .collect()
    }

    /// The actuators at each sample of the vehicle proper (rigid body and multibody): a dict
    /// with "time_s" (s) and, per engine name, an N×4 array of commanded δy, actual δy,
    /// commanded δz, actual δz in degrees. Empty without a flight computer, and for a spent
    /// body's view (it has none).
    #[getter]
    fn gimbals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let g = &self.inner.gimbals;
        if g.is_empty() || self.body != 0 {
            return Ok(d);
        }
        d.set_item(
            "time_s",
            PyArray1::from_vec(py, g.iter().map(|s| s.time_s).collect()),
        )?;
        for (i, name) in self.inner.engines.iter().enumerate() {
            let rows: Vec<Vec<f64>> = g
                .iter()
                .map(|s| {
                    let (c, a) = (s.commanded_rad[i], s.actual_rad[i]);
                    [c[0], a[0], c[1], a[1]]
                        .iter()
                        .map(|x| x.to_degrees())
                        .collect()
                })
                .collect();
            let arr =
                PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
            d.set_item(name, arr)?;
        }
        Ok(d)
    }

    /// Joint loads at each sample (multibody): a dict with "time_s" (s) and, per joint this
    /// body holds together, an N×3 array of axial force (N), shear force (N), bending moment
    /// (N·m); NaN while the joint is another body's or once it has let go. A spent body's view
    /// has its own joints from its separation on (a spent stage that keeps its boosters has
    /// theirs), and is empty when it has none; empty for the other granularities.
    #[getter]
    fn loads<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let f = &self.inner;
        // This body's joints: those it ever held together; its rows from its first.
        let owned = |j: usize| {
            f.load_owners
                .iter()
                .any(|(_, o)| o.get(j).copied().flatten() == Some(self.body))
        };
        let joints: Vec<usize> = (0..f.joints.len()).filter(|&j| owned(j)).collect();
        let Some(from) = f
            .load_owners
            .iter()
            .find_map(|(t, o)| o.contains(&Some(self.body)).then_some(*t))
        else {
            return Ok(d);
        };
        let l: Vec<_> = f.loads.iter().filter(|(t, _)| *t >= from).collect();
        d.set_item(
            "time_s",
            PyArray1::from_vec(py, l.iter().map(|(t, _)| *t).collect()),
        )?;
        for j in joints {
            let name = &f.joints[j];
            let rows: Vec<Vec<f64>> = l
                .iter()
                .map(|(t, v)| {
                    v.get(j)
                        .copied()
                        .flatten()
                        .filter(|_| f.load_owner(j, *t) == Some(self.body))
                        .map_or(vec![f64::NAN; 3], |x| x.to_vec())
                })
                .collect();
            let arr =
                PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
            d.set_item(name, arr)?;
        }
        Ok(d)
    }

    /// Numbers the granularity measured about itself (multibody: "max_joint_drift_m", rail
    /// exit times, smallest clearances), by name.
    #[getter]
    fn diagnostics(&self) -> std::collections::HashMap<String, f64> {
        self.inner.diagnostics.iter().cloned().collect()
    }

    /// Every transfer on the avionics buses, in the order they were tried: a dict of
    /// "time_s" (start on the wire, s; float64), "bus" ("A", "B" or the 458 link's name;
    /// list of str), "command_word" (uint16: the 1553B command word, or source << 8 |
    /// destination on the 458 link), "status_word" (int32, -1 where none came back),
    /// "data_words" (list of lists of int: 1553B data words or 458 payload bytes) and
    /// "outcome" (list of str: ok, no-response, parity-error, message-error, bus-lost; on the
    /// 458 link parity-error, crc-error, incomplete, framing-error, line-dead). Empty arrays for a vehicle without
    /// `[buses]`.
    #[getter]
    fn bus_log<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.inner.bus;
        let d = PyDict::new(py);
        d.set_item(
            "time_s",
            PyArray1::from_vec(py, b.iter().map(|r| r.time_s).collect()),
        )?;
        d.set_item("bus", b.iter().map(|r| r.bus.as_str()).collect::<Vec<_>>())?;
        d.set_item(
            "command_word",
            PyArray1::from_vec(py, b.iter().map(|r| r.command_word).collect()),
        )?;
        d.set_item(
            "status_word",
            PyArray1::from_vec(
                py,
                b.iter()
                    .map(|r| r.status_word.map_or(-1, i32::from))
                    .collect(),
            ),
        )?;
        d.set_item(
            "data_words",
            b.iter().map(|r| r.data_words.clone()).collect::<Vec<_>>(),
        )?;
        d.set_item("outcome", b.iter().map(|r| r.outcome).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// Per bus (A, B, the 458 link, then the bus `controller`: both 1553B buses, busy on
    /// either), the load summary: dicts with bus, transfers, errors, retries (on the other
    /// bus, counted on the bus retried on), mean_load and peak_load (fractions of a minor
    /// frame). Empty for a vehicle without `[buses]` and for a run not yet finished.
    #[getter]
    fn bus_stats<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .bus_stats
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("bus", &s.bus)?;
                d.set_item("transfers", s.transfers)?;
                d.set_item("errors", s.errors)?;
                d.set_item("retries", s.retries)?;
                d.set_item("mean_load", s.mean_load)?;
                d.set_item("peak_load", s.peak_load)?;
                Ok(d)
            })
            .collect()
    }

    /// Per-body flights by name (the vehicle proper first, then separated bodies).
    #[getter]
    fn bodies(&self, py: Python<'_>) -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        for (i, name) in self.inner.bodies.iter().enumerate() {
            // A body the granularity does not fly (the point mass's spent stages) has no
            // record: it is not listed.
            if i != 0 && !self.inner.samples.iter().any(|s| s.body == i) {
                continue;
            }
            d.set_item(name, Flight::new(self.inner.clone(), i))?;
        }
        Ok(d.unbind())
    }

    /// Name of the body these arrays belong to.
    #[getter]
    fn body(&self) -> String {
        self.inner.bodies[self.body].clone()
    }

    /// Vehicle name.
    #[getter]
    fn vehicle(&self) -> String {
        self.inner.vehicle.clone()
    }

    /// Granularity flown.
    #[getter]
    fn fidelity(&self) -> &'static str {
        self.inner.fidelity.name()
    }

    /// Physics step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt_s
    }

    /// Master seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// "completed", or the message of the guard or failure that stopped the run.
    #[getter]
    fn outcome(&self) -> String {
        outcome_text(&self.inner.outcome)
    }

    /// The event that ended the run (its `end` event, or the guard's: `guard_rate`, …), or
    /// None when it ran to its end time.
    #[getter]
    fn stopped_by(&self) -> Option<String> {
        self.inner.stopped_by.clone()
    }

    /// The state at time t (s), interpolated between samples but never across an event (the
    /// record has a row before and after each; at its time, the state after), as a dict.
    fn at<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        if let Ok(t) = t.extract::<f64>() {
            return Self::sample_dict(py, &self.one_at(t)?, &self.inner.bodies);
        }
        let times: Vec<f64> = t
            .extract()
            .map_err(|_| PyTypeError::new_err("t: a time in s, or a sequence or array of times"))?;
        // An array of times: every column as an array over them.
        let rows = times
            .iter()
            .map(|&t| self.one_at(t))
            .collect::<PyResult<Vec<Sample>>>()?;
        let d = PyDict::new(py);
        for (i, name) in Sample::COLUMNS.iter().enumerate() {
            let col: Vec<f64> = rows.iter().map(|s| s.values()[i]).collect();
            d.set_item(*name, PyArray1::from_vec(py, col))?;
        }
        d.set_item("body", &self.inner.bodies[self.body])?;
        Ok(d)
    }

    /// The flight's summary, a dict: ``apogee_m`` (``{"value", "time_s"}``, None while still
    /// climbing at the end), ``max_altitude_m``, ``max_dynamic_pressure_pa``, ``max_mach``,
    /// ``max_axial_load_g`` (each ``{"value", "time_s"}`` of the vehicle proper),
    /// ``rail_exit_speed_m_s`` (the Earth-relative speed off the launch rail and when; None
    /// without a rail), ``impacts``, ``end_time_s``, ``outcome`` (as :attr:`outcome`) and
    /// ``stopped_by``.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = self.inner.summary().to_json();
        v["outcome"] = serde_json::Value::String(outcome_text(&self.inner.outcome));
        py.import("json")?.call_method1("loads", (v.to_string(),))
    }

    /// The vehicle proper at its last engine cut-off, or None.
    fn cutoff<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        // A spent body has no engines of its own burning to a cut-off.
        if self.body != 0 {
            return Ok(None);
        }
        self.inner
            .cutoff()
            .map(|s| Self::sample_dict(py, &s, &self.inner.bodies))
            .transpose()
    }

    /// The `rocketsim run --json` document as a str (points at the times `at`, s).
    #[pyo3(signature = (at = None))]
    fn to_json(&self, at: Option<Vec<f64>>) -> String {
        let at = at.unwrap_or_else(|| self.inner.events.iter().map(|e| e.time_s).collect());
        self.inner.to_json(&at).to_string()
    }

    /// Every column (`columns`) as a pandas DataFrame, one row per sample, `time_s` a column.
    /// Needs pandas (`pip install pandas`, or the `rocketsim[pandas]` extra).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            if e.is_instance_of::<pyo3::exceptions::PyImportError>(py) {
                let err = pyo3::exceptions::PyImportError::new_err(
                    "to_pandas needs pandas: pip install pandas",
                );
                err.set_cause(py, Some(e));
                err
            } else {
                e
            }
        })?;
        pandas.getattr("DataFrame")?.call1((self.columns(py)?,))
    }

    /// Writes trajectory.csv and events.csv into `directory` (created if missing).
    fn write_csv(&self, directory: std::path::PathBuf) -> PyResult<()> {
        std::fs::create_dir_all(&directory)
            .map_err(|e| SimulationError::new_err(format!("{}: {e}", directory.display())))?;
        self.inner.write_csv(&directory).map_err(core_err)
    }

    /// Writes every file `rocketsim run --out` writes into `directory` (created if missing):
    /// the CSV files, bus_decoded.csv and bus.ch10 when the vehicle has buses, flight.czml and
    /// flight.kml. `vehicle` is the one flown (its buses and epoch date the files); ValueError
    /// for another. Returns the names of the files written.
    fn write(&self, directory: std::path::PathBuf, vehicle: &Vehicle) -> PyResult<Vec<String>> {
        if vehicle.inner.name != self.inner.vehicle {
            return Err(PyValueError::new_err(format!(
                "this flight is of vehicle `{}`, not `{}`: give the vehicle it flew",
                self.inner.vehicle, vehicle.inner.name
            )));
        }
        std::fs::create_dir_all(&directory)
            .map_err(|e| SimulationError::new_err(format!("{}: {e}", directory.display())))?;
        let files = self
            .inner
            .write_outputs(&directory, &vehicle.inner)
            .map_err(core_err)?;
        Ok(files.into_iter().map(String::from).collect())
    }

    fn __len__(&self) -> usize {
        self.samples().len()
    }

    fn __repr__(&self) -> String {
        let n = self.samples().len();
        format!(
            "<rocketsim.Flight {:?} {} body {:?}: {} samples, {} events, {}>",
            self.inner.vehicle,
            self.inner.fidelity.name(),
            self.inner.bodies[self.body],
            n,
            self.inner.events.len(),
            self.outcome()
        )
    }
}

/// Where a stepped run is: still flying, or finished (its record kept).
enum SimState {
    Running(Box<rocketsim_core::Simulation>),
    Finished {
        flight: Arc<rocketsim_core::Flight>,
        time_s: f64,
    },
}

/// A run in progress, stepped from Python.
///
/// The arguments are those of `rocketsim.simulate`. Step it with `step(n)` or `run_until(t)`,
/// read `time`, `finished` and `state` between steps, replace the flight computer's commands
/// with `set_attitude` / `set_gimbal` (degrees), and take the record with `flight()` (so far)
/// or `finish()` (run to the end). Stepped without overrides it flies exactly the flight
/// `simulate` returns (at point mass, which sizes its own sub-steps, stepped in other chunks
/// it flies to its error control: under a millimetre for the paper's flight). The GIL is
/// released while it steps.
#[pyclass(module = "rocketsim", frozen)]
struct Simulation {
    inner: std::sync::Mutex<SimState>,
}

fn parse_fidelity(fidelity: &str) -> PyResult<Fidelity> {
    Fidelity::parse(fidelity).ok_or_else(|| {
        InputError::new_err(format!(
            "fidelity: unknown fidelity {fidelity:?} (one of: {})",
            Fidelity::NAMES.join(", ")
        ))
    })
}

fn parse_seed(seed: &Bound<'_, PyAny>) -> PyResult<u64> {
    let bad = || InputError::new_err(format!("seed: must be a non-negative integer (got {seed})"));
    if seed.is_instance_of::<PyBool>() {
        return Err(bad());
    }
    seed.extract::<u64>().map_err(|_| bad())
}

/// `faults`: None, one "TERMINAL:KIND@TIME_S" string, or a sequence of them.
fn parse_faults(faults: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<FaultDecl>> {
    let Some(f) = faults else {
        return Ok(Vec::new());
    };
    let texts: Vec<String> = if f.is_instance_of::<PyString>() {
        vec![f.extract()?]
    } else {
        f.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "faults must be a list of \"TERMINAL:KIND@TIME_S\" strings (got {})",
                f.get_type().name().map_or("?".into(), |n| n.to_string())
            ))
        })?
    };
    texts
        .iter()
        .map(|t| parse_fault(t).map_err(|e| InputError::new_err(format!("faults: {e}"))))
        .collect()
}

/// The time of a run: once it has ended, that of its last sample (the core's clock stays at
/// the last whole step when `until` ends the run inside a step).
fn sim_time(sim: &rocketsim_core::Simulation) -> f64 {
    match sim.flight().samples.last() {
        Some(s) if sim.is_finished() => s.time_s,
        _ => sim.time(),
    }
}

impl Simulation {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, SimState>> {
        if flight_software::in_callback() {
            // The Simulation being stepped holds its lock while it runs its flight software.
            return Err(SimulationError::new_err(
                "a Simulation cannot be used from inside its flight software's start or cycle (it sees only its messages)",
            ));
        }
        self.inner.lock().map_err(|_| {
            SimulationError::new_err("this Simulation failed in an earlier step and cannot go on")
        })
    }

    /// Steps with `f` (GIL released) unless the run has ended; FlightStopped if a guard or
    /// failure has stopped it; otherwise whether it goes on.
    fn stepping(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut rocketsim_core::Simulation) -> PyResult<()> + Send,
    ) -> PyResult<bool> {
        py.detach(|| {
            let mut g = self.lock()?;
            match &mut *g {
                SimState::Running(sim) => {
                    if !sim.is_finished() {
                        f(sim)?;
                    }
                    stopped_err(sim.flight())?;
                    Ok(!sim.is_finished())
                }
                SimState::Finished { flight, .. } => stopped_err(flight).map(|()| false),
            }
        })
    }

    fn running_mut<T>(
        &self,
        what: &str,
        f: impl FnOnce(&mut rocketsim_core::Simulation) -> PyResult<T>,
    ) -> PyResult<T> {
        let mut g = self.lock()?;
        match &mut *g {
            SimState::Running(sim) => f(sim),
            SimState::Finished { .. } => Err(SimulationError::new_err(format!(
                "{what}: the run was finished (finish() returned its Flight)"
            ))),
        }
    }
}

/// Each warning as a Python `RuntimeWarning` (the `warnings` module's filters apply).
fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
    for w in warnings {
        let text = std::ffi::CString::new(w.as_str()).unwrap_or_default();
        PyErr::warn(py, &category, &text, 1)?;
    }
    Ok(())
}

/// Steps `sim` with `advance` (one step, or one span, of the core's) while it says the run
/// goes on, with the GIL released by the caller. Every ~0.1 s of wall time it takes the GIL to see whether a signal came (Ctrl-C):
/// a long flight stops promptly with KeyboardInterrupt, the run kept where it stopped; and
/// then it draws `progress`, if any.
fn fly_while(
    sim: &mut rocketsim_core::Simulation,
    mut advance: impl FnMut(&mut rocketsim_core::Simulation) -> bool,
    mut progress: Option<&mut Progress>,
) -> PyResult<()> {
    let mut checked = std::time::Instant::now();
    let mut n = 0u32;
    let flown = (|| {
        while !sim.is_finished() && advance(sim) {
            n = n.wrapping_add(1);
            // The clock itself is read only every 64 steps: a step is microseconds.
            if n.is_multiple_of(64) && checked.elapsed() >= std::time::Duration::from_millis(100) {
                checked = std::time::Instant::now();
                Python::attach(|py| -> PyResult<()> {
                    py.check_signals()?;
                    if let Some(p) = progress.as_deref_mut() {
                        p.draw(py, sim.time())?;
                    }
                    Ok(())
                })?;
            }
        }
        Ok(())
    })();
    if let Some(p) = progress {
        Python::attach(|py| p.clear(py))?;
    }
    flown
}

/// A progress line on Python's `sys.stderr` for a run that takes more than a second of wall
/// time: simulated time against the end time, with an estimate of what is left. It is written
/// through `sys.stderr` (not the process's stderr) so that Jupyter shows it; the CLI draws
/// its own with indicatif on the terminal.
struct Progress {
    start: std::time::Instant,
    t0: f64,
    t_end: f64,
    shown: bool,
}

impl Progress {
    fn new(sim: &rocketsim_core::Simulation) -> Self {
        Self {
            start: std::time::Instant::now(),
            t0: sim.time(),
            t_end: sim.end_time(),
            shown: false,
        }
    }

    fn write(py: Python<'_>, text: &str) -> PyResult<()> {
        let err = py.import("sys")?.getattr("stderr")?;
        if err.is_none() {
            return Ok(());
        }
        err.call_method1("write", (text,))?;
        err.call_method0("flush")?;
        Ok(())
    }

    fn draw(&mut self, py: Python<'_>, t: f64) -> PyResult<()> {
        let wall = self.start.elapsed().as_secs_f64();
        if wall < 1.0 {
            return Ok(());
        }
        let span = self.t_end - self.t0;
        let done = if span > 0.0 {
            ((t - self.t0) / span).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let width = 40;
        let filled = (done * width as f64).round() as usize;
        let eta = if done > 0.0 {
            format!("{:.0} s", wall * (1.0 - done) / done)
        } else {
            "?".into()
        };
        let line = format!(
            "\r{:>5.1} s [{}{}] t = {t:.1} of {:.1} s (ETA {eta})  ",
            wall,
            "#".repeat(filled),
            " ".repeat(width - filled),
            self.t_end
        );
        self.shown = true;
        Self::write(py, &line)
    }

    /// Takes the line away once the run is over (as the CLI's bar does).
    fn clear(&mut self, py: Python<'_>) -> PyResult<()> {
        if std::mem::take(&mut self.shown) {
            Self::write(py, &format!("\r{}\r", " ".repeat(80)))?;
        }
        Ok(())
    }
}

fn degrees_finite(name: &str, values: &[f64]) -> PyResult<()> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: the angles must be finite (got {values:?})"
        )))
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(
        text_signature = "(vehicle=None, fidelity='rigid-body', dt=None, until=None, seed=0, at=None, faults=None, allow_long_run=False, flight_software=None)"
    )]
    #[pyo3(signature = (vehicle = None, fidelity = "rigid-body", dt = None, until = None, seed = None, at = None, faults = None, allow_long_run = false, flight_software = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        vehicle: Option<&Bound<'_, PyAny>>,
        fidelity: &str,
        dt: Option<f64>,
        until: Option<f64>,
        seed: Option<&Bound<'_, PyAny>>,
        at: Option<Vec<f64>>,
        faults: Option<&Bound<'_, PyAny>>,
        allow_long_run: bool,
        flight_software: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let faults = parse_faults(faults)?;
        let vehicle = match vehicle {
            None => Arc::new(rocketsim_core::Vehicle::paper().map_err(input_err)?),
            Some(v) => match v.cast::<Vehicle>() {
                Ok(v) => v.get().inner.clone(),
                Err(_) => {
                    return Err(PyTypeError::new_err(format!(
                        "vehicle must be a rocketsim.Vehicle (got {})",
                        v.get_type().name()?
                    )));
                }
            },
        };
        let seed = match seed {
            None => 0,
            Some(s) => parse_seed(s)?,
        };
        let opts = RunOptions {
            fidelity: parse_fidelity(fidelity)?,
            dt_s: dt,
            until_s: until,
            seed,
            sample_at_s: at.unwrap_or_else(|| vehicle.sim.characterized_s.clone()),
            faults,
            allow_long_run,
            ..RunOptions::default()
        };
        let software = own_software(flight_software, &vehicle)?;
        let sim = py
            .detach(|| new_simulation(&vehicle, &opts, software))
            .map_err(core_err)?;
        warn_all(py, sim.warnings())?;
        Ok(Self {
            inner: std::sync::Mutex::new(SimState::Running(Box::new(sim))),
        })
    }

    /// Advances n steps of the grid, dt (fewer if the run ends); returns whether the run goes on
    /// (False once it has completed). Raises FlightStopped if a guard or a failure stops the
    /// flight, in this call or before it.
    #[pyo3(signature = (n = 1))]
    fn step(&self, py: Python<'_>, n: i64) -> PyResult<bool> {
        if n < 0 {
            return Err(PyValueError::new_err(format!(
                "n: the number of steps must be ≥ 0 (got {n})"
            )));
        }
        let mut left = n;
        self.stepping(py, |sim| {
            fly_while(
                sim,
                |s| {
                    left -= 1;
                    left >= 0 && s.step()
                },
                None,
            )
        })
    }

    /// Runs until time t (s from lift-off) or the end of the run; returns whether it goes on
    /// (False once it has completed). Raises FlightStopped as `step` does.
    fn run_until(&self, py: Python<'_>, t: f64) -> PyResult<bool> {
        if t.is_nan() {
            return Err(PyValueError::new_err(
                "t: must be a number of seconds (got nan)",
            ));
        }
        self.stepping(py, |sim| fly_while(sim, |s| s.step_span_until(t), None))
    }

    /// None while the run goes on; then "completed", or the message of the guard or failure
    /// that stopped it (as `Flight.outcome`).
    #[getter]
    fn outcome(&self) -> PyResult<Option<String>> {
        Ok(match &*self.lock()? {
            SimState::Running(sim) if !sim.is_finished() => None,
            SimState::Running(sim) => Some(outcome_text(&sim.flight().outcome)),
            SimState::Finished { flight, .. } => Some(outcome_text(&flight.outcome)),
        })
    }

    /// The event that ended the run (its `end` event, or the guard's: `guard_rate`, …);
    /// None while it goes on and when it ran to its end time.
    #[getter]
    fn stopped_by(&self) -> PyResult<Option<String>> {
        Ok(match &*self.lock()? {
            SimState::Running(sim) => sim.flight().stopped_by.clone(),
            SimState::Finished { flight, .. } => flight.stopped_by.clone(),
        })
    }

    /// Current time, s from lift-off.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(match &*self.lock()? {
            SimState::Running(sim) => sim_time(sim),
            SimState::Finished { time_s, .. } => *time_s,
        })
    }

    /// Whether the run has ended (its end event, its end time, or a guard that stopped it).
    #[getter]
    fn finished(&self) -> PyResult<bool> {
        Ok(match &*self.lock()? {
            SimState::Running(sim) => sim.is_finished(),
            SimState::Finished { .. } => true,
        })
    }

    /// The vehicle proper now, as a dict of columns with the keys and units of `Flight.at(t)`.
    ///
    /// At a recorded time (every record interval, every event) it is the recorded sample.
    /// Between them, the flight computer's columns (pitch_error_deg … lateral_yaw_deg) are
    /// NaN when the run has a computer: the core gives them only to recorded samples.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.lock()?;
        let (flight, t, current) = match &*g {
            SimState::Running(sim) if !sim.is_finished() => (sim.flight(), sim.time(), Some(sim)),
            SimState::Running(sim) => (sim.flight(), sim_time(sim), None),
            SimState::Finished { flight, time_s } => (&**flight, *time_s, None),
        };
        let recorded = flight
            .samples
            .iter()
            .rev()
            .find(|s| s.body == 0)
            .filter(|s| s.time_s == t || current.is_none());
        if let Some(s) = recorded {
            return Flight::sample_dict(py, s, &flight.bodies);
        }
        let sim = current.expect("an ended run has a recorded sample");
        let mut s = *sim
            .current_samples()
            .first()
            .ok_or_else(|| SimulationError::new_err("the run has no body to sample"))?;
        s.body = 0;
        let d = Flight::sample_dict(py, &s, &flight.bodies)?;
        if sim.has_computer() {
            let first = Flight::col("pitch_error_deg");
            for name in &Sample::COLUMNS[first..] {
                d.set_item(*name, f64::NAN)?;
            }
        }
        Ok(d)
    }

    /// Holds the attitude command at pitch, yaw, roll (degrees, launch frame) instead of the
    /// guidance program, until `clear_attitude()`. The flight computer steers to it (rigid
    /// body, multibody); the point mass takes it as its attitude. A rigid-body or multibody
    /// run of a vehicle without `[computer]` flies free, with nothing to steer to it: a
    /// ValueError says so.
    fn set_attitude(&self, pitch_deg: f64, yaw_deg: f64, roll_deg: f64) -> PyResult<()> {
        degrees_finite("set_attitude", &[pitch_deg, yaw_deg, roll_deg])?;
        self.running_mut("set_attitude", |sim| {
            sim.set_attitude_override(Some([
                pitch_deg.to_radians(),
                yaw_deg.to_radians(),
                roll_deg.to_radians(),
            ]))
            .map_err(PyValueError::new_err)
        })
    }

    /// Gives the attitude command back to the guidance program.
    fn clear_attitude(&self) -> PyResult<()> {
        self.running_mut("clear_attitude", |sim| {
            sim.set_attitude_override(None)
                .map_err(PyValueError::new_err)
        })
    }

    /// Commands the swing angles δy, δz (degrees) of the engine named `engine` instead of the
    /// flight computer's allocation, until `clear_gimbal(engine)`; the servos still follow at
    /// their rate and within their limits. ValueError if the engine is unknown or the run has
    /// no flight computer (point mass, or a vehicle without `[computer]`).
    fn set_gimbal(&self, engine: &str, dy_deg: f64, dz_deg: f64) -> PyResult<()> {
        degrees_finite("set_gimbal", &[dy_deg, dz_deg])?;
        self.running_mut("set_gimbal", |sim| {
            sim.set_gimbal_override(engine, Some([dy_deg.to_radians(), dz_deg.to_radians()]))
                .map_err(PyValueError::new_err)
        })
    }

    /// Gives the engine named `engine` back to the flight computer's allocation.
    fn clear_gimbal(&self, engine: &str) -> PyResult<()> {
        self.running_mut("clear_gimbal", |sim| {
            sim.set_gimbal_override(engine, None)
                .map_err(PyValueError::new_err)
        })
    }

    /// The record so far, as a `Flight` (a copy: it does not grow as the run goes on).
    fn flight(&self) -> PyResult<Flight> {
        let inner = match &*self.lock()? {
            SimState::Running(sim) if !sim.is_finished() => {
                // The core puts the bus transfers into the record when the run ends.
                let mut f = sim.flight().clone();
                f.bus = sim.bus_records().to_vec();
                Arc::new(f)
            }
            SimState::Running(sim) => Arc::new(sim.flight().clone()),
            SimState::Finished { flight, .. } => flight.clone(),
        };
        Ok(Flight::new(inner, 0))
    }

    /// Runs to the end (GIL released) and returns the record; afterwards the Simulation
    /// keeps only that record (stepping does nothing, overrides raise SimulationError).
    fn finish(&self, py: Python<'_>) -> PyResult<Flight> {
        let flight = py.detach(|| -> PyResult<Arc<rocketsim_core::Flight>> {
            let mut g = self.lock()?;
            if let SimState::Finished { flight, .. } = &*g {
                return Ok(flight.clone());
            }
            let SimState::Running(sim) = &mut *g else {
                unreachable!("checked above");
            };
            while sim.step_span() {}
            let time_s = sim_time(sim);
            let flight = Arc::new(sim.flight().clone());
            *g = SimState::Finished {
                flight: flight.clone(),
                time_s,
            };
            Ok(flight)
        })?;
        Ok(Flight::new(flight, 0))
    }

    fn __repr__(&self) -> PyResult<String> {
        Ok(match &*self.lock()? {
            SimState::Running(sim) => format!(
                "<rocketsim.Simulation {:?} {} at t = {} s{}>",
                sim.vehicle().name,
                sim.flight().fidelity.name(),
                sim_time(sim),
                if sim.is_finished() { ", finished" } else { "" }
            ),
            SimState::Finished { flight, time_s } => format!(
                "<rocketsim.Simulation {:?} {} at t = {time_s} s, finished>",
                flight.vehicle,
                flight.fidelity.name()
            ),
        })
    }
}

/// A Python object's flight software for `vehicle` (None: the built-in).
fn own_software(
    obj: Option<&Bound<'_, PyAny>>,
    vehicle: &rocketsim_core::Vehicle,
) -> PyResult<Option<Box<dyn rocketsim_core::fsw::FlightSoftware>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    // "tcp://HOST:PORT": a flight software in another process, over a socket.
    if let Ok(url) = obj.extract::<String>() {
        let address = rocketsim_core::fsw::socket::parse_address(&url)
            .map_err(|e| InputError::new_err(format!("flight_software: {e}")))?;
        let remote = obj.py().detach(|| {
            rocketsim_core::fsw::socket::RemoteFlightSoftware::connect(
                vehicle,
                &address,
                std::time::Duration::from_secs(10),
            )
        });
        return match remote {
            Ok(r) => Ok(Some(Box::new(r))),
            Err(e) => Err(SimulationError::new_err(format!(
                "flight_software: {} ({})",
                e.message, e.outcome
            ))),
        };
    }
    let sw = flight_software::PyFlightSoftware::new(
        obj,
        rocketsim_core::fsw::Interface::of(vehicle),
        vehicle.imus.iter().map(|i| i.name.clone()).collect(),
    )?;
    Ok(Some(Box::new(sw)))
}

/// A run of `vehicle` flown by `software` (None: the built-in flight software).
fn new_simulation(
    vehicle: &rocketsim_core::Vehicle,
    opts: &RunOptions,
    software: Option<Box<dyn rocketsim_core::fsw::FlightSoftware>>,
) -> Result<rocketsim_core::Simulation, Error> {
    match software {
        Some(s) => rocketsim_core::Simulation::with_flight_software(vehicle, opts, s),
        None => rocketsim_core::Simulation::new(vehicle, opts),
    }
}

/// Flies a vehicle; see `rocketsim.simulate` for the documented signature.
#[pyfunction]
#[pyo3(signature = (vehicle, fidelity, dt, until, seed, at, faults = None, allow_long_run = false, progress = false, flight_software = None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    vehicle: &Vehicle,
    fidelity: &str,
    dt: Option<f64>,
    until: Option<f64>,
    seed: u64,
    at: Option<Vec<f64>>,
    faults: Option<&Bound<'_, PyAny>>,
    allow_long_run: bool,
    progress: bool,
    flight_software: Option<&Bound<'_, PyAny>>,
) -> PyResult<Flight> {
    let fidelity = parse_fidelity(fidelity)?;
    let faults = parse_faults(faults)?;
    let sample_at_s = at.unwrap_or_else(|| vehicle.inner.sim.characterized_s.clone());
    let opts = RunOptions {
        fidelity,
        dt_s: dt,
        until_s: until,
        seed,
        sample_at_s,
        faults,
        allow_long_run,
        ..RunOptions::default()
    };
    let v = vehicle.inner.clone();
    let software = own_software(flight_software, &v)?;
    let mut sim = py
        .detach(move || new_simulation(&v, &opts, software))
        .map_err(core_err)?;
    warn_all(py, sim.warnings())?;
    let mut progress = progress.then(|| Progress::new(&sim));
    let flight = py.detach(move || -> PyResult<rocketsim_core::Flight> {
        fly_while(&mut sim, |s| s.step_span(), progress.as_mut())?;
        Ok(sim.finish())
    })?;
    Ok(Flight::new(Arc::new(flight), 0))
}

/// `rocketsim.target`: solves a problem file (see the Python wrapper's docstring) and returns
/// its result as a dict; the shaped programmes are written to `out` when given.
#[pyfunction]
#[pyo3(signature = (problem, vehicle = None, fidelity = None, out = None))]
fn _target<'py>(
    py: Python<'py>,
    problem: std::path::PathBuf,
    vehicle: Option<&Vehicle>,
    fidelity: Option<&str>,
    out: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    use rocketsim_core::targeting::{self, Ending, Problem};
    let text = std::fs::read_to_string(&problem).map_err(|e| {
        input_err(InputErrors(vec![rocketsim_core::InputError::new(
            problem.display().to_string(),
            format!("file not found or unreadable: {e}"),
        )]))
    })?;
    let dir = problem
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .to_path_buf();
    let name = problem.display().to_string();
    let given = vehicle.map(|v| (*v.inner).clone());
    let mut p = py
        .detach(|| Problem::from_toml(&name, &text, &dir, given))
        .map_err(input_err)?;
    if let Some(f) = fidelity {
        p.fidelity = parse_fidelity(f)?;
    }
    let s = py
        .detach(|| targeting::solve(&p, &mut |_| {}))
        .map_err(core_err)?;
    let tables = s.tables(&p);
    let mut set = match &out {
        Some(d) => {
            std::fs::create_dir_all(d)
                .map_err(|e| SimulationError::new_err(format!("{}: {e}", d.display())))?;
            for (_, file, csv) in &tables {
                rocketsim_core::record::write_atomic(&d.join(file), csv.as_bytes())
                    .map_err(core_err)?;
            }
            let abs = std::fs::canonicalize(d).unwrap_or_else(|_| d.clone());
            s.assignments(&p, &abs)
        }
        None => s.assignments(&p, std::path::Path::new(".")),
    };
    if out.is_none() {
        set.retain(|a| {
            !tables
                .iter()
                .any(|(key, _, _)| a.starts_with(&format!("{key}=")))
        });
    }
    let d = PyDict::new(py);
    d.set_item("converged", s.ending == Ending::Converged)?;
    d.set_item(
        "ending",
        match &s.ending {
            Ending::Converged => "converged",
            Ending::IterationLimit => "iteration-limit",
            Ending::Stalled => "stalled",
            Ending::FlightFailed(_) => "flight-failed",
        },
    )?;
    d.set_item("message", &s.message)?;
    let params = PyDict::new(py);
    for (k, x) in &s.parameters {
        params.set_item(k, x)?;
    }
    d.set_item("parameters", params)?;
    d.set_item("set", set)?;
    let history = PyList::empty(py);
    for step in &s.history {
        let h = PyDict::new(py);
        h.set_item("number", step.number)?;
        h.set_item("parameters", step.parameters.clone())?;
        h.set_item("worst", step.worst)?;
        h.set_item("objective", step.objective)?;
        h.set_item("projected_gradient", step.projected_gradient)?;
        h.set_item("flights", step.flights)?;
        history.append(h)?;
    }
    d.set_item("history", history)?;
    let outcomes = PyList::empty(py);
    for o in &s.outcomes {
        let h = PyDict::new(py);
        h.set_item("what", &o.what)?;
        h.set_item("value", o.value)?;
        h.set_item("target", o.target)?;
        h.set_item("tolerance", o.tolerance)?;
        h.set_item("met", o.met)?;
        outcomes.append(h)?;
    }
    d.set_item("outcomes", outcomes)?;
    d.set_item("flights", s.flights)?;
    d.set_item("flight", Flight::new(Arc::new(s.flight), 0))?;
    Ok(d)
}

/// A Flight from the state `Flight.__reduce__` pickled: its record's bytes and its body.
#[pyfunction]
fn _flight_from_state(state: &[u8], body: usize) -> PyResult<Flight> {
    let f = rocketsim_core::Flight::from_bytes(state).map_err(PyValueError::new_err)?;
    if body >= f.bodies.len() {
        return Err(PyValueError::new_err(format!(
            "body {body}: the record has {} bodies",
            f.bodies.len()
        )));
    }
    Ok(Flight::new(Arc::new(f), body))
}

/// The name the embedded campaign goes by in messages.
const PAPER_CAMPAIGN_NAME: &str = "<embedded>/paper/campaign.toml";

/// One run's row: (run, drawn values, results, failure).
type RowTuple = (u64, Vec<f64>, Vec<f64>, String);

fn row_tuple(r: rocketsim_core::campaign::Row) -> RowTuple {
    (r.run, r.values, r.results, r.failure)
}

/// A Monte Carlo campaign (see `rocketsim.montecarlo`): the vehicle, its dispersions read
/// from a campaign file's text, a granularity and a master seed.
#[pyclass(module = "rocketsim", frozen, name = "_Campaign")]
struct Campaign {
    inner: Arc<CoreCampaign>,
}

#[pymethods]
impl Campaign {
    /// `text` None: the paper vehicle's campaign (`name` is then ignored). `at` (a flight
    /// time, s) or `at_event` (an event's name): each row also holds the state there (the
    /// columns of `mc --at` / `--at-event`).
    #[new]
    #[pyo3(signature = (vehicle, name, text, fidelity, seed, at=None, at_event=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        vehicle: &Vehicle,
        name: &str,
        text: Option<&str>,
        fidelity: &str,
        seed: u64,
        at: Option<f64>,
        at_event: Option<String>,
    ) -> PyResult<Self> {
        let fidelity = parse_fidelity(fidelity)?;
        let (name, text) = match text {
            Some(t) => (name, t),
            None => (PAPER_CAMPAIGN_NAME, PAPER_CAMPAIGN),
        };
        let at = match (at, at_event) {
            (Some(_), Some(_)) => {
                return Err(InputError::new_err(
                    "at, at_event: give one instant, a time or an event, not both",
                ));
            }
            (Some(t), None) => Some(rocketsim_core::campaign::AtPoint::Time(t)),
            (None, Some(e)) => Some(rocketsim_core::campaign::AtPoint::Event(e)),
            (None, None) => None,
        };
        let v = vehicle.inner.clone();
        let c = py.detach(|| -> PyResult<CoreCampaign> {
            let d = parse_dispersions(name, text, &v).map_err(input_err)?;
            let mut c = CoreCampaign::new((*v).clone(), d, fidelity, seed);
            if let Some(at) = &at {
                at.check(&c.vehicle)
                    .map_err(|e| input_err(InputErrors(vec![e])))?;
            }
            c.at = at;
            Ok(c)
        })?;
        Ok(Self { inner: Arc::new(c) })
    }

    /// Every column of a row, in order: run, the dispersed keys, the results, failure.
    fn header(&self) -> Vec<String> {
        self.inner.header()
    }

    /// Flies run `k` (GIL released) and returns its row.
    fn run(&self, py: Python<'_>, k: u64) -> RowTuple {
        let c = self.inner.clone();
        py.detach(move || row_tuple(c.run(k)))
    }

    /// Flies runs `0..n` on every core (GIL released); the rows in run order.
    fn run_all(&self, py: Python<'_>, n: u64) -> Vec<RowTuple> {
        use rayon::prelude::*;
        let c = self.inner.clone();
        py.detach(move || {
            (0..n)
                .into_par_iter()
                .map(|k| row_tuple(c.run(k)))
                .collect()
        })
    }
}

/// US76 atmosphere at each altitude (m): four arrays T (K), p (Pa), ρ (kg/m³), a (m/s).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn atmosphere_arrays<'py>(
    py: Python<'py>,
    alt_m: PyReadonlyArray1<'py, f64>,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let alt = alt_m.as_array();
    let n = alt.len();
    let (mut t, mut p, mut rho, mut a) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for &h in alt.iter() {
        let s = Atmosphere::Us76.at(h);
        t.push(s.temperature_k);
        p.push(s.pressure_pa);
        rho.push(s.density_kg_m3);
        a.push(s.speed_of_sound_m_s);
    }
    Ok((
        PyArray1::from_vec(py, t),
        PyArray1::from_vec(py, p),
        PyArray1::from_vec(py, rho),
        PyArray1::from_vec(py, a),
    ))
}

/// WGS84 J2 gravitation in north-east-down at each (lat°, lon°, alt m): an N×3 array, m/s².
#[pyfunction]
fn gravity_array<'py>(
    py: Python<'py>,
    lat_deg: PyReadonlyArray1<'py, f64>,
    lon_deg: PyReadonlyArray1<'py, f64>,
    alt_m: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (lat, lon, alt) = (lat_deg.as_array(), lon_deg.as_array(), alt_m.as_array());
    if lat.len() != lon.len() || lat.len() != alt.len() {
        return Err(PyValueError::new_err(
            "lat_deg, lon_deg and alt_m must have the same length",
        ));
    }
    let model = GravityModel::wgs84_j2();
    let mut out = Vec::with_capacity(lat.len() * 3);
    for i in 0..lat.len() {
        if !(-90.0..=90.0).contains(&lat[i]) {
            return Err(PyValueError::new_err(format!(
                "lat_deg must be within [-90, 90] (got {})",
                lat[i]
            )));
        }
        let g = gravity_ned(&model, &Geodetic::from_deg(lat[i], lon[i], alt[i]));
        out.extend_from_slice(&[g.x, g.y, g.z]);
    }
    PyArray1::from_vec(py, out).reshape([lat.len(), 3])
}

/// Names of the granularities and whether each can be flown in this build.
#[pyfunction]
fn fidelities() -> Vec<(&'static str, bool)> {
    Fidelity::NAMES
        .iter()
        .map(|n| (*n, Fidelity::parse(n).is_some_and(|f| f.is_available())))
        .collect()
}

/// The osculating orbit of an Earth-centred inertial state: a dict of the trajectory's orbit
/// columns (`sma_m` … `specific_energy_j_kg`; NaN where an element is not defined).
#[pyfunction]
#[pyo3(signature = (position_eci_m, velocity_eci_m_s, mu_m3_s2 = rocketsim_core::env::constants::MU_EARTH_M3_S2, radius_m = rocketsim_core::env::constants::WGS84_A_M))]
fn orbital_elements<'py>(
    py: Python<'py>,
    position_eci_m: [f64; 3],
    velocity_eci_m_s: [f64; 3],
    mu_m3_s2: f64,
    radius_m: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let o = rocketsim_core::env::OrbitalElements::of(
        &rocketsim_core::na::Vector3::from(position_eci_m),
        &rocketsim_core::na::Vector3::from(velocity_eci_m_s),
        mu_m3_s2,
        radius_m,
    );
    let d = PyDict::new(py);
    let deg = f64::to_degrees;
    for (k, x) in [
        ("sma_m", o.sma_m),
        ("ecc", o.ecc),
        ("inc_deg", deg(o.inc_rad)),
        ("raan_deg", deg(o.raan_rad)),
        ("argp_deg", deg(o.argp_rad)),
        ("true_anomaly_deg", deg(o.true_anomaly_rad)),
        ("apoapsis_alt_m", o.apoapsis_alt_m),
        ("periapsis_alt_m", o.periapsis_alt_m),
        ("inertial_speed_m_s", o.speed_m_s),
        ("inertial_fpa_deg", deg(o.flight_path_angle_rad)),
        ("specific_energy_j_kg", o.energy_j_kg),
    ] {
        d.set_item(k, x)?;
    }
    Ok(d)
}

/// Column names of a flight record, in order.
#[pyfunction]
fn column_names() -> Vec<&'static str> {
    Sample::COLUMNS.to_vec()
}

#[pymodule]
fn _rocketsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Vehicle>()?;
    m.add_class::<Flight>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<Campaign>()?;
    m.add_class::<flight_software::BuiltinFlightSoftwarePy>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(orbital_elements, m)?)?;
    m.add_function(wrap_pyfunction!(atmosphere_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_array, m)?)?;
    m.add_function(wrap_pyfunction!(fidelities, m)?)?;
    m.add_function(wrap_pyfunction!(column_names, m)?)?;
    m.add_function(wrap_pyfunction!(_flight_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_target, m)?)?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("FlightStopped", m.py().get_type::<FlightStopped>())?;
    m.add("MAX_STEPS", rocketsim_core::sim::MAX_STEPS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
