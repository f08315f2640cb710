//! The FMI 2.0 co-simulation C API over [`rocketsim_core::cosim::CoSimulation`].
//!
//! Every entry point checks its pointers, runs inside `catch_unwind` (a panic must not cross
//! the C boundary: it is reported as `fmi2Fatal` with its message) and reports errors through
//! the importer's logger with the text the CLI prints. Nothing here knows any physics.
//!
//! FMI 2.0's statuses as the standard gives them: fmi2Discard when the flight ends inside a
//! communication step (then `fmi2GetBooleanStatus(fmi2Terminated)` reads true and
//! `fmi2GetRealStatus(fmi2LastSuccessfulTime)` says when), and for a status the instance
//! does not keep; fmi2Error for a refused call, after which the instance takes nothing but
//! `fmi2Reset`, `fmi2FreeInstance` and the getters (for diagnosis) — the simulation cannot go
//! on with it.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use rocketsim_core::Vehicle;
use rocketsim_core::cosim::{
    CoSimulation, Phase, SETTINGS_FILE, StepEnd, VEHICLE_FILE, guid, parse_settings,
};

type Fmi2Component = *mut c_void;
type Fmi2Env = *mut c_void;
type Fmi2Status = c_int;
type Fmi2Boolean = c_int;
type Fmi2ValueReference = c_uint;

const OK: Fmi2Status = 0;
const WARNING: Fmi2Status = 1;
const DISCARD: Fmi2Status = 2;
const ERROR: Fmi2Status = 3;
const FATAL: Fmi2Status = 4;

const CO_SIMULATION: c_int = 1;

/// `fmi2CallbackLogger`: printf-style; this FMU passes a message without conversions.
type Logger =
    unsafe extern "C" fn(Fmi2Env, *const c_char, Fmi2Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`, as the standard lays it out.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(Fmi2Env, Fmi2Status)>,
    component_environment: Fmi2Env,
}

struct Instance {
    name: CString,
    callbacks: Fmi2CallbackFunctions,
    debug_logging: bool,
    cosim: CoSimulation,
    /// Strings handed out by `fmi2GetString`, valid until its next call.
    strings: Vec<CString>,
    /// The call that returned fmi2Error (or fmi2Fatal), if one did: the instance is dead
    /// until `fmi2Reset`.
    failed: Option<String>,
}

/// The calls an instance takes after fmi2Error: FMI 2.0 leaves it only `fmi2Reset` and
/// `fmi2FreeInstance`; the getters and the log switch stay open to find out what went wrong
/// (the Reference FMUs' error state allows the same).
const AFTER_ERROR: &[&str] = &[
    "fmi2Reset",
    "fmi2SetDebugLogging",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

fn c_text(s: &str) -> CString {
    // An interior NUL would truncate the message; '%' would be read as a conversion by a
    // printf-style logger given no arguments.
    CString::new(s.replace('\0', " ").replace('%', "%%")).unwrap_or_default()
}

fn log_with(callbacks: &Fmi2CallbackFunctions, instance: &CStr, status: Fmi2Status, message: &str) {
    let Some(logger) = callbacks.logger else {
        return;
    };
    let category = c_text(match status {
        OK => "logAll",
        WARNING => "logStatusWarning",
        DISCARD => "logStatusDiscard",
        ERROR => "logStatusError",
        _ => "logStatusFatal",
    });
    let msg = c_text(message);
    // SAFETY: the importer gave this logger for this purpose; every string is NUL-terminated
    // and outlives the call.
    unsafe {
        logger(
            callbacks.component_environment,
            instance.as_ptr(),
            status,
            category.as_ptr(),
            msg.as_ptr(),
        )
    }
}

impl Instance {
    fn log(&self, status: Fmi2Status, message: &str) {
        if status != OK || self.debug_logging {
            log_with(&self.callbacks, &self.name, status, message);
        }
    }

    /// Reports a failed call and returns its status; an error leaves the instance dead.
    fn fail(&mut self, status: Fmi2Status, call: &str, message: &str) -> Fmi2Status {
        self.log(status, &format!("{call}: {message}"));
        if status >= ERROR && self.failed.is_none() {
            self.failed = Some(call.to_string());
        }
        status
    }

    fn result(&mut self, call: &str, r: Result<(), String>) -> Fmi2Status {
        match r {
            Ok(()) => OK,
            Err(e) => self.fail(ERROR, call, &e),
        }
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance `c`, turning a null instance into fmi2Error and a panic into
/// fmi2Fatal, both reported.
unsafe fn with_instance(
    c: Fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Instance) -> Fmi2Status,
) -> Fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is one fmi2Instantiate returned and fmi2FreeInstance has
    // not freed (the standard's contract with the importer).
    let inst = unsafe { &mut *(c as *mut Instance) };
    if let Some(at) = &inst.failed
        && !AFTER_ERROR.contains(&call)
    {
        let msg = format!(
            "{call}: refused, `{at}` returned fmi2Error and FMI 2.0 lets this instance go no further: call fmi2Reset or fmi2FreeInstance"
        );
        log_with(&inst.callbacks, &inst.name, ERROR, &msg);
        return ERROR;
    }
    let callbacks = inst.callbacks;
    let name = inst.name.clone();
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(s) => s,
        Err(p) => {
            // A panic leaves the instance in no known state.
            inst.failed.get_or_insert_with(|| call.to_string());
            log_with(
                &callbacks,
                &name,
                FATAL,
                &format!(
                    "{call}: internal error (a bug in rocketsim, please report it): {}",
                    panic_text(p.as_ref())
                ),
            );
            FATAL
        }
    }
}

/// The slice behind an importer's (pointer, length), or None if it is null with a length.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes arrays of n elements (the standard's contract).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as for `slice`.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

unsafe fn str_arg(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: a non-null fmi2String is NUL-terminated.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// The directory a `fmuResourceLocation` URI names (`file:///dir`, `file:/dir`,
/// `file://localhost/dir`, percent-encoded).
fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .ok_or_else(|| format!("the resource location `{uri}` is not a file: URI"))?;
    // Bytes, not characters: `%` may be followed by anything, a multi-byte character too,
    // and only two hexadecimal digits make an escape (RFC 3986's pct-encoded).
    let hex = |b: u8| char::from(b).to_digit(16).map(|d| d as u8);
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let escape = (bytes[i] == b'%')
            .then(|| Some((hex(*bytes.get(i + 1)?)?, hex(*bytes.get(i + 2)?)?)))
            .flatten();
        match escape {
            Some((hi, lo)) => {
                out.push(hi << 4 | lo);
                i += 3;
            }
            None => {
                out.push(bytes[i]);
                i += 1;
            }
        }
    }
    let path = String::from_utf8(out)
        .map_err(|_| format!("the resource location `{uri}` is not UTF-8"))?;
    Ok(PathBuf::from(path))
}

fn load(resources: &std::path::Path, expected_guid: Option<&str>) -> Result<CoSimulation, String> {
    let settings_path = resources.join(SETTINGS_FILE);
    let settings = std::fs::read_to_string(&settings_path)
        .map_err(|e| format!("{}: {e}", settings_path.display()))?;
    let fidelity = parse_settings(&settings)?;
    let vehicle = Vehicle::load(resources.join(VEHICLE_FILE)).map_err(|e| e.to_string())?;
    let own = guid(&vehicle, fidelity)?;
    if let Some(g) = expected_guid
        && g != own
    {
        return Err(format!(
            "the model description's GUID {g} is not this FMU's ({own}): its resources or its library come from another FMU"
        ));
    }
    Ok(CoSimulation::new(vehicle, fidelity))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // The standard lets the importer free its struct after this call: keep a copy.
    // SAFETY: non-null, laid out as the standard's struct.
    let callbacks = unsafe { *functions };
    // SAFETY: NUL-terminated strings or null.
    let name = unsafe { str_arg(instance_name) }.unwrap_or_else(|| "rocketsim".into());
    let cname = c_text(&name);
    let result = catch_unwind(AssertUnwindSafe(|| {
        if fmu_type != CO_SIMULATION {
            return Err(
                "this FMU is for co-simulation only (fmi2CoSimulation); it has no model exchange"
                    .to_string(),
            );
        }
        // SAFETY: as above.
        let uri = unsafe { str_arg(resource_location) }
            .ok_or("no resource location given: the FMU's resources/ directory is needed")?;
        let dir = resource_dir(&uri)?;
        // SAFETY: as above.
        let guid = unsafe { str_arg(fmu_guid) };
        load(&dir, guid.as_deref())
    }));
    let cosim = match result {
        Ok(Ok(c)) => c,
        Ok(Err(e)) => {
            log_with(&callbacks, &cname, ERROR, &format!("fmi2Instantiate: {e}"));
            return std::ptr::null_mut();
        }
        Err(p) => {
            log_with(
                &callbacks,
                &cname,
                FATAL,
                &format!(
                    "fmi2Instantiate: internal error (a bug in rocketsim): {}",
                    panic_text(p.as_ref())
                ),
            );
            return std::ptr::null_mut();
        }
    };
    let inst = Box::new(Instance {
        name: cname,
        callbacks,
        debug_logging: logging_on != 0,
        cosim,
        strings: Vec::new(),
        failed: None,
    });
    inst.log(OK, "instantiated");
    Box::into_raw(inst) as Fmi2Component
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a component fmi2Instantiate returned, freed once (the standard's contract).
    let inst = unsafe { Box::from_raw(c as *mut Instance) };
    let _ = catch_unwind(AssertUnwindSafe(|| drop(inst)));
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetDebugLogging", |i| {
            i.debug_logging = logging_on != 0;
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Fmi2Boolean,
    _stop_time: f64,
) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetupExperiment", |i| {
            let r = i.cosim.setup_experiment(Some(start_time));
            i.result("fmi2SetupExperiment", r)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2EnterInitializationMode", |i| {
            let r = i.cosim.enter_initialization();
            i.result("fmi2EnterInitializationMode", r)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2ExitInitializationMode", |i| {
            let r = i.cosim.exit_initialization();
            i.result("fmi2ExitInitializationMode", r)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2Terminate", |i| {
            let r = i.cosim.terminate();
            i.result("fmi2Terminate", r)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2Reset", |i| {
            i.cosim.reset();
            i.failed = None;
            OK
        })
    }
}

/// Gets `n` values of one type through `get`, reporting the first error.
unsafe fn get_values<T: Copy>(
    c: Fmi2Component,
    call: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut T,
    get: impl Fn(&mut Instance, u32) -> Result<T, String>,
) -> Fmi2Status {
    unsafe {
        with_instance(c, call, |i| {
            let (Some(vr), Some(out)) = (slice(vr, n), slice_mut(value, n)) else {
                return i.fail(ERROR, call, "null array for a non-zero count");
            };
            for (r, o) in vr.iter().zip(out.iter_mut()) {
                match get(i, *r) {
                    Ok(x) => *o = x,
                    Err(e) => return i.fail(ERROR, call, &e),
                }
            }
            OK
        })
    }
}

/// Sets `n` values of one type through `set`, reporting the first error.
unsafe fn set_values<T: Copy>(
    c: Fmi2Component,
    call: &str,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const T,
    set: impl Fn(&mut Instance, u32, T) -> Result<(), String>,
) -> Fmi2Status {
    unsafe {
        with_instance(c, call, |i| {
            let (Some(vr), Some(vals)) = (slice(vr, n), slice(value, n)) else {
                return i.fail(ERROR, call, "null array for a non-zero count");
            };
            for (r, x) in vr.iter().zip(vals) {
                if let Err(e) = set(i, *r, *x) {
                    return i.fail(ERROR, call, &e);
                }
            }
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> Fmi2Status {
    unsafe { get_values(c, "fmi2GetReal", vr, n, value, |i, r| i.cosim.get_real(r)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut c_int,
) -> Fmi2Status {
    unsafe {
        get_values(c, "fmi2GetInteger", vr, n, value, |i, r| {
            i.cosim.get_integer(r)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        get_values(c, "fmi2GetBoolean", vr, n, value, |i, r| {
            i.cosim.get_boolean(r).map(c_int::from)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut *const c_char,
) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetString", |i| {
            let (Some(vr), Some(out)) = (slice(vr, n), slice_mut(value, n)) else {
                return i.fail(ERROR, "fmi2GetString", "null array for a non-zero count");
            };
            let mut strings = Vec::with_capacity(n);
            for r in vr {
                match i.cosim.get_string(*r) {
                    Ok(s) => strings.push(CString::new(s.replace('\0', " ")).unwrap_or_default()),
                    Err(e) => return i.fail(ERROR, "fmi2GetString", &e),
                }
            }
            for (o, s) in out.iter_mut().zip(&strings) {
                *o = s.as_ptr();
            }
            // The pointers stay valid until the next fmi2GetString, as the standard asks.
            i.strings = strings;
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> Fmi2Status {
    unsafe {
        set_values(c, "fmi2SetReal", vr, n, value, |i, r, x| {
            i.cosim.set_real(r, x)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const c_int,
) -> Fmi2Status {
    unsafe {
        set_values(c, "fmi2SetInteger", vr, n, value, |i, r, x| {
            i.cosim.set_integer(r, x)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        set_values(c, "fmi2SetBoolean", vr, n, value, |i, r, x| {
            i.cosim.set_boolean(r, x != 0)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const *const c_char,
) -> Fmi2Status {
    unsafe {
        set_values(c, "fmi2SetString", vr, n, value, |i, r, p| {
            let s = str_arg(p).ok_or("a null string")?;
            i.cosim.set_string(r, &s)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        with_instance(c, "fmi2DoStep", |i| {
            match i
                .cosim
                .do_step(current_communication_point, communication_step_size)
            {
                Ok(StepEnd::Done) => OK,
                Ok(StepEnd::Ended { at_s, why }) => i.fail(
                    DISCARD,
                    "fmi2DoStep",
                    &format!(
                        "the flight ended at {at_s} s ({why}): fmi2Terminated is true and fmi2LastSuccessfulTime is {at_s} s; the outputs are its last state"
                    ),
                ),
                Err(e) => i.fail(ERROR, "fmi2DoStep", &e),
            }
        })
    }
}

fn unsupported(c: Fmi2Component, call: &str, why: &str) -> Fmi2Status {
    // SAFETY: forwarded from an entry point's component.
    unsafe { with_instance(c, call, |i| i.fail(ERROR, call, why)) }
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    unsupported(
        c,
        "fmi2CancelStep",
        "steps run synchronously: there is none to cancel",
    )
}

/// `fmi2StatusKind`: the standard's numbering.
const DO_STEP_STATUS: c_int = 0;
const PENDING_STATUS: c_int = 1;
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

/// Answers a status inquiry: `get` gives the value of a kind the instance keeps, `None` for
/// one it does not (fmi2Discard, as FMI 2.0 asks of a slave that cannot give a status).
/// FMI 2.0 allows the inquiries while stepping, after a step that ended early and after
/// fmi2Terminate.
unsafe fn status<T>(
    c: Fmi2Component,
    call: &str,
    kind: c_int,
    value: *mut T,
    get: impl FnOnce(&CoSimulation, c_int) -> Option<T>,
) -> Fmi2Status {
    unsafe {
        with_instance(c, call, |i| {
            let phase = i.cosim.phase();
            if !matches!(phase, Phase::Stepping | Phase::Ended | Phase::Terminated) {
                return i.fail(
                    ERROR,
                    call,
                    &format!(
                        "not allowed in the {phase:?} state: the status is kept from fmi2ExitInitializationMode on"
                    ),
                );
            }
            if value.is_null() {
                return i.fail(ERROR, call, "null pointer for the value");
            }
            match get(&i.cosim, kind) {
                Some(v) => {
                    // SAFETY: non-null, the importer's variable of this type.
                    *value = v;
                    OK
                }
                None => {
                    let why = match kind {
                        DO_STEP_STATUS | PENDING_STATUS => {
                            "no step is pending: fmi2DoStep runs synchronously and never returns fmi2Pending"
                        }
                        LAST_SUCCESSFUL_TIME => {
                            "fmi2LastSuccessfulTime is a Real status (fmi2GetRealStatus)"
                        }
                        TERMINATED => "fmi2Terminated is a Boolean status (fmi2GetBooleanStatus)",
                        _ => "no such fmi2StatusKind",
                    };
                    i.fail(DISCARD, call, why)
                }
            }
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    unsafe { status(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        status(c, "fmi2GetRealStatus", kind, value, |co, k| {
            (k == LAST_SUCCESSFUL_TIME).then(|| co.time())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut c_int,
) -> Fmi2Status {
    unsafe { status(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        status(c, "fmi2GetBooleanStatus", kind, value, |co, k| {
            (k == TERMINATED).then(|| c_int::from(co.finished()))
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Fmi2Status {
    unsafe { status(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, _state: *mut *mut c_void) -> Fmi2Status {
    unsupported(
        c,
        "fmi2GetFMUstate",
        "the state cannot be saved (canGetAndSetFMUstate is false)",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, _state: *mut c_void) -> Fmi2Status {
    unsupported(
        c,
        "fmi2SetFMUstate",
        "the state cannot be restored (canGetAndSetFMUstate is false)",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    _state: *mut *mut c_void,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2FreeFMUstate",
        "no state is ever saved (canGetAndSetFMUstate is false)",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    _state: *mut c_void,
    _size: *mut usize,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2SerializedFMUstateSize",
        "the state cannot be serialised",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    _state: *mut c_void,
    _bytes: *mut c_char,
    _size: usize,
) -> Fmi2Status {
    unsupported(c, "fmi2SerializeFMUstate", "the state cannot be serialised")
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    _bytes: *const c_char,
    _size: usize,
    _state: *mut *mut c_void,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2DeSerializeFMUstate",
        "the state cannot be serialised",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2GetDirectionalDerivative",
        "providesDirectionalDerivative is false",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2SetRealInputDerivatives",
        "inputs are held over a step (canInterpolateInputs is false)",
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2GetRealOutputDerivatives",
        "maxOutputDerivativeOrder is 0",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations_of_every_spelling_name_the_directory() {
        for uri in [
            "file:///tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
        ] {
            assert_eq!(
                resource_dir(uri).unwrap(),
                PathBuf::from("/tmp/a b/resources"),
                "{uri}"
            );
        }
        assert!(resource_dir("http://x/resources").is_err());
    }

    #[test]
    fn a_percent_before_a_character_of_several_bytes_is_no_escape_and_no_panic() {
        // "é" is two bytes in UTF-8: escaped it decodes; unescaped after a `%` (an importer
        // that pastes a path into `file://`) it is kept as it is, with the `%`. Slicing the
        // URI at byte offsets cut that character and panicked.
        let dir = |uri: &str| resource_dir(uri).unwrap();
        assert_eq!(
            dir("file:///tmp/%C3%A9t%C3%A9/r"),
            PathBuf::from("/tmp/été/r")
        );
        assert_eq!(dir("file:///tmp/100%é/r"), PathBuf::from("/tmp/100%é/r"));
        assert_eq!(dir("file:///tmp/a%é"), PathBuf::from("/tmp/a%é"));
        assert_eq!(dir("file:///tmp/%41%"), PathBuf::from("/tmp/A%"));
        // Two hexadecimal digits make an escape, nothing else does.
        assert_eq!(dir("file:///t/%4"), PathBuf::from("/t/%4"));
        assert_eq!(dir("file:///t/%zz%41"), PathBuf::from("/t/%zzA"));
        assert_eq!(dir("file:///t/%2541"), PathBuf::from("/t/%41"));
        // An escape that leaves the path no UTF-8 is refused with a message.
        let e = resource_dir("file:///t/%FF").unwrap_err();
        assert!(e.contains("not UTF-8"), "{e}");
    }

    #[test]
    fn a_logged_percent_is_not_a_conversion() {
        assert_eq!(c_text("2 % of h").to_str().unwrap(), "2 %% of h");
    }
}
