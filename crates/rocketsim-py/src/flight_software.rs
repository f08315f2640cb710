//! Flight software in Python: an object whose `cycle(t_s, received)` the simulation calls at
//! each computer cycle, and the built-in flight software as a Python class.
//!
//! The messages cross as dicts, `{message: {field: value}}`, every value a float in the
//! field's declared unit, exact to the bit both ways (so a Python object that forwards to
//! `BuiltinFlightSoftware` flies the built-in's flight, byte for byte):
//! - `received`: the messages that arrived this cycle; `received["sequence"]` holds, for each
//!   event fired since the last cycle, its time.
//! - the returned dict: the messages to send; `"sequence_command"`: `{event: time_s}` fires
//!   those events at those times (at once if not later than now); `"telemetry"` (optional):
//!   `{"navigation": {"imu", "position_m", "velocity_m_s", "quaternion"}, "attitude_error_rad",
//!   "lateral_yaw_rad", "events": [(name, cause)], "stop": (name, cause)}`.
//! - `start(t_s, alignment)` (optional): before the first cycle, `alignment[imu] =
//!   {"position_m", "velocity_m_s", "quaternion"}` (quaternion `[w, x, y, z]`, body → launch
//!   frame); it may return `{"telemetry": ...}` too.

use std::cell::Cell;
use std::sync::{Arc, Mutex};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rocketsim_core::fsw::{
    Alignment, Direction, FlightSoftware, FswError, Interface, Messages, NavigatedState, Outbox,
    PortKind, Telemetry,
};
use rocketsim_core::na::{Quaternion, UnitQuaternion, Vector3};

thread_local! {
    /// Whether this thread is inside a Python flight software's call (a Simulation must not
    /// be used from there: it is the one being stepped).
    static IN_CALLBACK: Cell<bool> = const { Cell::new(false) };
}

/// Whether the present thread is running a Python flight software for a simulation.
pub fn in_callback() -> bool {
    IN_CALLBACK.with(|c| c.get())
}

struct Entered;

impl Entered {
    fn new() -> Entered {
        IN_CALLBACK.with(|c| c.set(true));
        Entered
    }
}

impl Drop for Entered {
    fn drop(&mut self) {
        IN_CALLBACK.with(|c| c.set(false));
    }
}

/// A Python object flying the vehicle as its flight software.
pub struct PyFlightSoftware {
    obj: Py<PyAny>,
    interface: Interface,
    imu_names: Vec<String>,
}

impl PyFlightSoftware {
    /// `obj`, with a `cycle` method, for a vehicle of interface `interface` and IMUs named
    /// `imu_names`; a TypeError if it has no callable `cycle`.
    pub fn new(
        obj: &Bound<'_, PyAny>,
        interface: Interface,
        imu_names: Vec<String>,
    ) -> PyResult<PyFlightSoftware> {
        let ok = obj
            .getattr("cycle")
            .map(|c| c.is_callable())
            .unwrap_or(false);
        if !ok {
            return Err(PyTypeError::new_err(format!(
                "flight_software must have a method cycle(t_s, received) (got {})",
                obj.get_type().name()?
            )));
        }
        Ok(PyFlightSoftware {
            obj: obj.clone().unbind(),
            interface,
            imu_names,
        })
    }
}

/// The error of a Python call, with its traceback.
fn python_error(py: Python<'_>, what: &str, e: PyErr) -> FswError {
    let text = py
        .import("traceback")
        .and_then(|tb| {
            tb.call_method1(
                "format_exception",
                (e.get_type(py), e.value(py), e.traceback(py)),
            )
        })
        .and_then(|lines| lines.extract::<Vec<String>>())
        .map(|l| l.concat())
        .unwrap_or_else(|_| e.to_string());
    FswError::software(format!("{what} raised {}", text.trim_end()))
}

impl FlightSoftware for PyFlightSoftware {
    fn start(
        &mut self,
        t_s: f64,
        alignment: &[Alignment],
        telemetry: &mut Telemetry,
    ) -> Result<(), FswError> {
        let _in = Entered::new();
        Python::attach(|py| {
            let obj = self.obj.bind(py);
            if !obj.hasattr("start").unwrap_or(false) {
                return Ok(());
            }
            let a = alignment_dict(py, &self.imu_names, alignment)
                .map_err(|e| python_error(py, "building the alignment", e))?;
            let got = obj
                .call_method1("start", (t_s, a))
                .map_err(|e| python_error(py, "start()", e))?;
            if got.is_none() {
                return Ok(());
            }
            let d = got.cast::<PyDict>().map_err(|_| {
                FswError::software("start() must return None or a dict with \"telemetry\"")
            })?;
            if let Some(tel) = d.get_item("telemetry").ok().flatten() {
                read_telemetry(&tel, &self.imu_names, telemetry)?;
            }
            Ok(())
        })
    }

    fn cycle(&mut self, t_s: f64, received: &Messages, out: &mut Outbox) -> Result<(), FswError> {
        let _in = Entered::new();
        Python::attach(|py| {
            let rx = messages_dict(py, &self.interface, received)
                .map_err(|e| python_error(py, "building the received messages", e))?;
            let got = self
                .obj
                .bind(py)
                .call_method1("cycle", (t_s, rx))
                .map_err(|e| python_error(py, "cycle()", e))?;
            read_outbox(&got, &self.interface, &self.imu_names, out)
        })
    }

    fn command_attitude(&mut self, attitude_rad: Option<[f64; 3]>) -> Result<(), String> {
        let _in = Entered::new();
        Python::attach(|py| {
            let obj = self.obj.bind(py);
            if !obj.hasattr("command_attitude").unwrap_or(false) {
                return Err(
                    "this flight software takes no attitude command (its object has no method command_attitude(attitude_rad))"
                        .to_string(),
                );
            }
            obj.call_method1("command_attitude", (attitude_rad.map(|a| a.to_vec()),))
                .map(|_| ())
                .map_err(|e| e.to_string())
        })
    }
}

fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn quat(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// `{imu: {"position_m", "velocity_m_s", "quaternion"}}`.
fn alignment_dict<'py>(
    py: Python<'py>,
    imu_names: &[String],
    alignment: &[Alignment],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for a in alignment {
        let e = PyDict::new(py);
        e.set_item("position_m", vec3(&a.r_m))?;
        e.set_item("velocity_m_s", vec3(&a.v_m_s))?;
        e.set_item("quaternion", quat(&a.q))?;
        d.set_item(&imu_names[a.imu], e)?;
    }
    Ok(d)
}

/// The messages there, `{port: {field: value}}` (the `sequence` port: only the events that
/// fired).
pub fn messages_dict<'py>(
    py: Python<'py>,
    interface: &Interface,
    m: &Messages,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, p) in interface.ports.iter().enumerate() {
        let Some(values) = m.get(k) else { continue };
        let fields = PyDict::new(py);
        for (f, x) in p.fields.iter().zip(values) {
            let partial = matches!(p.kind, PortKind::Sequence | PortKind::SequenceCommand);
            if partial && x.is_nan() {
                continue;
            }
            fields.set_item(&f.name, *x)?;
        }
        d.set_item(&p.name, fields)?;
    }
    Ok(d)
}

/// The ports going `direction` named in `d` into `m` (the `sequence` ports may name a few of
/// their events; every other port all its fields).
pub fn read_messages(
    d: &Bound<'_, PyDict>,
    interface: &Interface,
    direction: Direction,
    m: &mut Messages,
    skip: &[&str],
) -> Result<(), FswError> {
    for (key, value) in d.iter() {
        let name: String = key
            .extract()
            .map_err(|_| FswError::software(format!("a message name must be a str (got {key})")))?;
        if skip.contains(&name.as_str()) {
            continue;
        }
        let Some(port) = interface.port(&name) else {
            let known: Vec<&str> = interface
                .ports_going(direction)
                .map(|(_, p)| p.name.as_str())
                .collect();
            return Err(FswError::software(format!(
                "no message `{name}` {}; the messages are {}",
                match direction {
                    Direction::FromSoftware => "to send",
                    Direction::ToSoftware => "to receive",
                },
                known.join(", ")
            )));
        };
        let p = &interface.ports[port];
        if p.direction != direction {
            return Err(FswError::software(format!(
                "`{name}` goes the other way: it is a message the flight software {}",
                match p.direction {
                    Direction::ToSoftware => "receives, not one it sends",
                    Direction::FromSoftware => "sends, not one it receives",
                }
            )));
        }
        let fields = value
            .cast::<PyDict>()
            .map_err(|_| FswError::software(format!("`{name}` must be a dict of field: value")))?;
        let partial = matches!(p.kind, PortKind::Sequence | PortKind::SequenceCommand);
        let values = m.set(port);
        values.clear();
        values.resize(p.fields.len(), f64::NAN);
        for (fk, fv) in fields.iter() {
            let field: String = fk.extract().map_err(|_| {
                FswError::software(format!("`{name}`: a field name must be a str (got {fk})"))
            })?;
            let Some(i) = p.fields.iter().position(|f| f.name == field) else {
                return Err(FswError::software(format!(
                    "`{name}` has no field `{field}`; its fields are {}",
                    field_list(p)
                )));
            };
            values[i] = fv.extract::<f64>().map_err(|_| {
                FswError::software(format!(
                    "`{name}.{field}` must be a number (got {})",
                    fv.get_type()
                        .name()
                        .map_or("?".to_string(), |n| n.to_string())
                ))
            })?;
        }
        if !partial && let Some(i) = values.iter().position(|x| x.is_nan()) {
            return Err(FswError::software(format!(
                "`{name}` lacks field `{}` (or it is NaN); its fields are {}",
                p.fields[i].name,
                field_list(p)
            )));
        }
    }
    Ok(())
}

fn field_list(p: &rocketsim_core::fsw::Port) -> String {
    p.fields
        .iter()
        .map(|f| format!("{} ({})", f.name, f.unit))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The dict a `cycle` returned into `out`.
fn read_outbox(
    got: &Bound<'_, PyAny>,
    interface: &Interface,
    imu_names: &[String],
    out: &mut Outbox,
) -> Result<(), FswError> {
    let d = got.cast::<PyDict>().map_err(|_| {
        FswError::software(format!(
            "cycle() must return a dict of messages {{message: {{field: value}}}} (got {})",
            got.get_type()
                .name()
                .map_or("?".to_string(), |n| n.to_string())
        ))
    })?;
    read_messages(
        d,
        interface,
        Direction::FromSoftware,
        &mut out.messages,
        &["telemetry"],
    )?;
    if let Some(tel) = d.get_item("telemetry").ok().flatten() {
        read_telemetry(&tel, imu_names, &mut out.telemetry)?;
    }
    Ok(())
}

fn floats<const N: usize>(v: &Bound<'_, PyAny>, what: &str) -> Result<[f64; N], FswError> {
    let xs: Vec<f64> = v
        .extract()
        .map_err(|_| FswError::software(format!("telemetry `{what}` must be {N} numbers")))?;
    xs.try_into()
        .map_err(|_| FswError::software(format!("telemetry `{what}` must be {N} numbers")))
}

fn pair(v: &Bound<'_, PyAny>, what: &str) -> Result<(String, String), FswError> {
    v.extract()
        .map_err(|_| FswError::software(format!("telemetry `{what}` must be (name, cause)")))
}

/// The telemetry dict `tel` into `out`.
fn read_telemetry(
    tel: &Bound<'_, PyAny>,
    imu_names: &[String],
    out: &mut Telemetry,
) -> Result<(), FswError> {
    let d = tel
        .cast::<PyDict>()
        .map_err(|_| FswError::software("`telemetry` must be a dict"))?;
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| FswError::software("telemetry keys must be str"))?;
        match key.as_str() {
            "navigation" => {
                if v.is_none() {
                    out.navigation = None;
                    continue;
                }
                let n = v
                    .cast::<PyDict>()
                    .map_err(|_| FswError::software("telemetry `navigation` must be a dict"))?;
                let get = |name: &str| {
                    n.get_item(name).ok().flatten().ok_or_else(|| {
                        FswError::software(format!(
                            "telemetry `navigation` lacks `{name}` (it has imu, position_m, velocity_m_s, quaternion)"
                        ))
                    })
                };
                let imu_name: String = get("imu")?.extract().map_err(|_| {
                    FswError::software("telemetry `navigation.imu` must be an IMU's name")
                })?;
                let imu = imu_names
                    .iter()
                    .position(|n| *n == imu_name)
                    .ok_or_else(|| {
                        FswError::software(format!(
                            "telemetry `navigation.imu`: no IMU `{imu_name}` (the IMUs are {})",
                            imu_names.join(", ")
                        ))
                    })?;
                let r: [f64; 3] = floats(&get("position_m")?, "navigation.position_m")?;
                let vel: [f64; 3] = floats(&get("velocity_m_s")?, "navigation.velocity_m_s")?;
                let q: [f64; 4] = floats(&get("quaternion")?, "navigation.quaternion")?;
                if !r.iter().chain(&vel).chain(&q).all(|x| x.is_finite()) {
                    return Err(FswError::software(
                        "telemetry `navigation` must be finite numbers",
                    ));
                }
                out.navigation = Some(NavigatedState {
                    imu,
                    r_m: Vector3::from(r),
                    v_m_s: Vector3::from(vel),
                    // As given, to the bit (a state the flight software renormalises itself).
                    q: UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
                });
            }
            "attitude_error_rad" => out.attitude_error_rad = floats(&v, "attitude_error_rad")?,
            "lateral_yaw_rad" => {
                out.lateral_yaw_rad = v.extract().map_err(|_| {
                    FswError::software("telemetry `lateral_yaw_rad` must be a number")
                })?;
            }
            "events" => {
                let list = v.cast::<PyList>().map_err(|_| {
                    FswError::software("telemetry `events` must be a list of (name, cause)")
                })?;
                for e in list.iter() {
                    out.notices.push(pair(&e, "events")?);
                }
            }
            "stop" => {
                if !v.is_none() {
                    out.stop = Some(pair(&v, "stop")?);
                }
            }
            other => {
                return Err(FswError::software(format!(
                    "unknown telemetry `{other}` (known: navigation, attitude_error_rad, lateral_yaw_rad, events, stop)"
                )));
            }
        }
    }
    Ok(())
}

/// The telemetry `t` as the dict [`read_telemetry`] reads.
fn telemetry_dict<'py>(
    py: Python<'py>,
    imu_names: &[String],
    t: &Telemetry,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some(n) = &t.navigation {
        let nav = PyDict::new(py);
        nav.set_item("imu", &imu_names[n.imu])?;
        nav.set_item("position_m", vec3(&n.r_m))?;
        nav.set_item("velocity_m_s", vec3(&n.v_m_s))?;
        nav.set_item("quaternion", quat(&n.q))?;
        d.set_item("navigation", nav)?;
    }
    d.set_item("attitude_error_rad", t.attitude_error_rad.to_vec())?;
    d.set_item("lateral_yaw_rad", t.lateral_yaw_rad)?;
    if !t.notices.is_empty() {
        let l = PyList::empty(py);
        for (n, c) in &t.notices {
            l.append(PyTuple::new(py, [n, c])?)?;
        }
        d.set_item("events", l)?;
    }
    if let Some((n, c)) = &t.stop {
        d.set_item("stop", PyTuple::new(py, [n, c])?)?;
    }
    Ok(d)
}

/// The built-in flight software, callable from Python.
///
/// `BuiltinFlightSoftware(vehicle)`; `start(t_s, alignment)` and `cycle(t_s, received)` take
/// and return what the simulation gives and expects of a Python flight software, so an
/// object that forwards to it flies the built-in's flight.
#[pyclass(module = "rocketsim", frozen, name = "BuiltinFlightSoftware")]
pub struct BuiltinFlightSoftwarePy {
    inner: Mutex<Box<rocketsim_core::fsw::BuiltinFlightSoftware>>,
    interface: Interface,
    imu_names: Vec<String>,
    buffers: Mutex<(Messages, Outbox)>,
}

fn software_err(e: FswError) -> PyErr {
    PyValueError::new_err(e.message)
}

#[pymethods]
impl BuiltinFlightSoftwarePy {
    #[new]
    fn new(vehicle: &Bound<'_, super::Vehicle>) -> PyResult<Self> {
        let v: Arc<rocketsim_core::Vehicle> = vehicle.get().inner.clone();
        let interface = Interface::of(&v);
        let inner =
            rocketsim_core::fsw::BuiltinFlightSoftware::new(&v, &interface).ok_or_else(|| {
                PyValueError::new_err(
                    "the vehicle declares no [computer]: it has no built-in flight software",
                )
            })?;
        Ok(BuiltinFlightSoftwarePy {
            inner: Mutex::new(Box::new(inner)),
            buffers: Mutex::new((Messages::new(&interface), Outbox::new(&interface))),
            imu_names: v.imus.iter().map(|i| i.name.clone()).collect(),
            interface,
        })
    }

    /// Aligns it at `t_s` on `alignment` (as `start` of a Python flight software receives
    /// it); returns `{"telemetry": ...}`.
    fn start<'py>(
        &self,
        py: Python<'py>,
        t_s: f64,
        alignment: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut list = Vec::new();
        for (k, v) in alignment.iter() {
            let name: String = k.extract()?;
            let imu = self
                .imu_names
                .iter()
                .position(|n| *n == name)
                .ok_or_else(|| PyValueError::new_err(format!("alignment: no IMU `{name}`")))?;
            let e = v.cast::<PyDict>()?;
            let get = |n: &str| -> PyResult<Bound<'py, PyAny>> {
                e.get_item(n)?.ok_or_else(|| {
                    PyValueError::new_err(format!("alignment of `{name}` lacks `{n}`"))
                })
            };
            let r: [f64; 3] = get("position_m")?.extract()?;
            let vel: [f64; 3] = get("velocity_m_s")?.extract()?;
            let q: [f64; 4] = get("quaternion")?.extract()?;
            list.push(Alignment {
                imu,
                r_m: Vector3::from(r),
                v_m_s: Vector3::from(vel),
                q: UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
            });
        }
        let mut tel = Telemetry::default();
        self.lock_inner()?
            .start(t_s, &list, &mut tel)
            .map_err(software_err)?;
        let d = PyDict::new(py);
        d.set_item("telemetry", telemetry_dict(py, &self.imu_names, &tel)?)?;
        Ok(d)
    }

    /// One cycle at `t_s` on the messages `received`; returns the messages it sends, with
    /// `"telemetry"`.
    fn cycle<'py>(
        &self,
        py: Python<'py>,
        t_s: f64,
        received: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut b = self
            .buffers
            .lock()
            .map_err(|_| PyValueError::new_err("this flight software failed in an earlier call"))?;
        let (rx, out) = &mut *b;
        rx.clear();
        read_messages(received, &self.interface, Direction::ToSoftware, rx, &[])
            .map_err(software_err)?;
        out.clear();
        self.lock_inner()?
            .cycle(t_s, rx, out)
            .map_err(software_err)?;
        let d = messages_dict(py, &self.interface, &out.messages)?;
        d.set_item(
            "telemetry",
            telemetry_dict(py, &self.imu_names, &out.telemetry)?,
        )?;
        Ok(d)
    }

    /// Replaces the guidance programme by the attitude (pitch, yaw, roll, rad, launch frame)
    /// until called with None.
    #[pyo3(signature = (attitude_rad))]
    fn command_attitude(&self, attitude_rad: Option<[f64; 3]>) -> PyResult<()> {
        self.lock_inner()?
            .command_attitude(attitude_rad)
            .map_err(PyValueError::new_err)
    }
}

impl BuiltinFlightSoftwarePy {
    fn lock_inner(
        &self,
    ) -> PyResult<std::sync::MutexGuard<'_, Box<rocketsim_core::fsw::BuiltinFlightSoftware>>> {
        self.inner
            .lock()
            .map_err(|_| PyValueError::new_err("this flight software failed in an earlier call"))
    }
}
