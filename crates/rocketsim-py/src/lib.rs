//! The Python module `rocketsim` (its compiled half, `rocketsim._rocketsim`).
//!
//! A thin layer over rocketsim-core's public API: it converts arguments, releases the GIL
//! while a flight runs, and turns results into numpy arrays. The pure-Python half in
//! `python/rocketsim/` adds broadcasting and documentation.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rocketsim_core::env::environment::gravity_ned;
use rocketsim_core::env::{Atmosphere, Geodetic, GravityModel};
use rocketsim_core::record::{Outcome, Sample};
use rocketsim_core::{Error, Fidelity, InputErrors, Override, RunOptions};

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

fn input_err(e: InputErrors) -> PyErr {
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
        Ok(Self { inner: Arc::new(v) })
    }

    /// Loads and validates a vehicle file (TOML and the CSV tables it names).
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        let v = rocketsim_core::Vehicle::load(&path).map_err(input_err)?;
        Ok(Self { inner: Arc::new(v) })
    }

    /// A copy with declared values replaced, by dotted key: {"engines.core_1.thrust_scale": 0.98}.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut list = Vec::new();
        for (k, v) in overrides.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("override keys must be str"))?;
            let value = toml_value(&key, &v)?;
            list.push(Override::new(key, value));
        }
        let v = self.inner.with_overrides(&list).map_err(input_err)?;
        Ok(Self { inner: Arc::new(v) })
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

    /// The summary `rocketsim validate` prints.
    fn summary(&self) -> String {
        self.inner.summary()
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
}

impl Flight {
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
        let d = PyDict::new(py);
        for (i, name) in Sample::COLUMNS.iter().enumerate() {
            d.set_item(*name, PyArray1::from_vec(py, self.column(i)))?;
        }
        Ok(d)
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
    /// with "time" (s) and, per engine name, an N×4 array of commanded δy, actual δy,
    /// commanded δz, actual δz in degrees. Empty without a flight computer.
    #[getter]
    fn gimbals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let g = &self.inner.gimbals;
        if g.is_empty() {
            return Ok(d);
        }
        d.set_item(
            "time",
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

    /// Joint loads at each sample (multibody): a dict with "time" (s) and, per joint name, an
    /// N×3 array of axial force (N), shear force (N), bending moment (N·m); NaN once the joint
    /// has let go. Empty for the other granularities.
    #[getter]
    fn loads<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let l = &self.inner.loads;
        if l.is_empty() {
            return Ok(d);
        }
        d.set_item(
            "time",
            PyArray1::from_vec(py, l.iter().map(|(t, _)| *t).collect()),
        )?;
        for (j, name) in self.inner.joints.iter().enumerate() {
            let rows: Vec<Vec<f64>> = l
                .iter()
                .map(|(_, v)| {
                    v.get(j)
                        .copied()
                        .flatten()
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

    /// Per-body flights by name (the vehicle proper first, then separated bodies).
    #[getter]
    fn bodies(&self, py: Python<'_>) -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        for (i, name) in self.inner.bodies.iter().enumerate() {
            d.set_item(
                name,
                Flight {
                    inner: self.inner.clone(),
                    body: i,
                },
            )?;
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
        match &self.inner.outcome {
            Outcome::Completed => "completed".into(),
            Outcome::Stopped(m) => m.clone(),
        }
    }

    /// The state at time t (s), interpolated between samples, as a dict of columns.
    fn at<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.at(self.body, t).ok_or_else(|| {
            let (lo, hi) = {
                let v = self.samples();
                (
                    v.first().map_or(f64::NAN, |s| s.time_s),
                    v.last().map_or(f64::NAN, |s| s.time_s),
                )
            };
            PyValueError::new_err(format!(
                "t = {t} s is outside the record of body {:?} ({lo} s to {hi} s)",
                self.inner.bodies[self.body]
            ))
        })?;
        Self::sample_dict(py, &s, &self.inner.bodies)
    }

    /// The vehicle proper at its last engine cut-off, or None.
    fn cutoff<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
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

    /// Writes trajectory.csv and events.csv into `directory` (created if missing).
    fn write_csv(&self, directory: std::path::PathBuf) -> PyResult<()> {
        std::fs::create_dir_all(&directory)
            .map_err(|e| SimulationError::new_err(format!("{}: {e}", directory.display())))?;
        self.inner.write_csv(&directory).map_err(core_err)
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

/// Flies a vehicle; see `rocketsim.simulate` for the documented signature.
#[pyfunction]
#[pyo3(signature = (vehicle, fidelity, dt, until, seed, at))]
fn simulate(
    py: Python<'_>,
    vehicle: &Vehicle,
    fidelity: &str,
    dt: Option<f64>,
    until: Option<f64>,
    seed: u64,
    at: Option<Vec<f64>>,
) -> PyResult<Flight> {
    let fidelity = Fidelity::parse(fidelity).ok_or_else(|| {
        InputError::new_err(format!(
            "fidelity: unknown fidelity {fidelity:?} (one of: {})",
            Fidelity::NAMES.join(", ")
        ))
    })?;
    let sample_at_s = at.unwrap_or_else(|| vehicle.inner.sim.characterized_s.clone());
    let opts = RunOptions {
        fidelity,
        dt_s: dt,
        until_s: until,
        seed,
        sample_at_s,
    };
    let v = vehicle.inner.clone();
    let flight = py
        .detach(move || rocketsim_core::simulate(&v, &opts))
        .map_err(core_err)?;
    Ok(Flight {
        inner: Arc::new(flight),
        body: 0,
    })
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

/// Column names of a flight record, in order.
#[pyfunction]
fn column_names() -> Vec<&'static str> {
    Sample::COLUMNS.to_vec()
}

#[pymodule]
fn _rocketsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Vehicle>()?;
    m.add_class::<Flight>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(atmosphere_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_array, m)?)?;
    m.add_function(wrap_pyfunction!(fidelities, m)?)?;
    m.add_function(wrap_pyfunction!(column_names, m)?)?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    Ok(())
}
