//! The 34 FMI 2.0 functions, generic over the model. `export_fmu!` wraps each in a
//! `#[no_mangle] extern "C"` function; everything here checks its pointers, follows the
//! state machine, reports errors through the logger and never lets a panic escape.
//!
//! # Safety
//! Every `unsafe fn` here is an FMI 2.0 entry point: the caller (an FMI master) must pass
//! what the standard requires: `c` a component returned by `instantiate` of this FMU and not
//! yet freed (NULL is refused), array pointers valid for the given lengths (NULL is refused
//! when the length is not 0), strings NUL-terminated.
#![allow(clippy::missing_safety_doc)] // said once above, for all of them

use crate::fmu_state::{self, Snapshot};
use crate::instance::{model_guid, FmuState, Instance, INSTANCE_MAGIC, STATE_MAGIC};
use crate::logger::{Category, Logger};
use crate::state::{self as st, State};
use crate::CoSimModel;
use fmi_sys::fmi2::*;
use model_description::{Causality, Kind};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

type Res = Result<fmi2Status, String>;

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// The instance behind `c`, if `c` looks like a live instance of this FMU.
unsafe fn instance<'a, M: CoSimModel>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() || !(c as usize).is_multiple_of(std::mem::align_of::<Instance<M>>()) {
        return None;
    }
    let inst = &mut *(c as *mut Instance<M>);
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// Runs `f` on the instance after the state-machine check, catching panics.
unsafe fn call<M: CoSimModel>(
    c: fmi2Component,
    name: &str,
    mask: u16,
    f: impl FnOnce(&mut Instance<M>) -> Res,
) -> fmi2Status {
    let Some(inst) = instance::<M>(c) else {
        return ERROR;
    };
    let ptr: *mut Instance<M> = inst;
    if inst.state.bit() & mask == 0 {
        inst.logger.error(&format!(
            "{name}: illegal call sequence: not allowed in state {:?}",
            inst.state
        ));
        return ERROR;
    }
    if inst.logger.enabled(Category::Calls) {
        inst.logger
            .log(OK, Category::Calls, &format!("{name} at t = {}", inst.time));
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *ptr))) {
        Ok(Ok(status)) => status,
        Ok(Err(msg)) => {
            (*ptr).logger.error(&format!("{name}: {msg}"));
            ERROR
        }
        Err(p) => {
            let inst = &mut *ptr;
            inst.logger.error(&format!(
                "{name}: internal error (panic: {}); the instance can only be reset or freed",
                panic_message(&*p)
            ));
            inst.state = State::Error;
            ERROR
        }
    }
}

unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but n = {n}"));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but n = {n}"));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

unsafe fn string<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

// ---- class functions -------------------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

// ---- creation and destruction ------------------------------------------------------------

/// fmi2Instantiate: checks every argument, then allocates an independent instance.
pub unsafe fn instantiate<M: CoSimModel>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let f = &*functions;
        let name = string(instance_name).unwrap_or("");
        let logger = Logger::new(
            f.logger,
            f.componentEnvironment,
            if name.is_empty() { "?" } else { name },
            logging_on != 0,
        );
        if name.is_empty() {
            logger.error("fmi2Instantiate: instanceName is NULL, empty or not UTF-8");
            return std::ptr::null_mut();
        }
        if fmu_type != fmi2Type_fmi2CoSimulation {
            logger.error(&format!(
                "fmi2Instantiate: {} supports Co-Simulation only (fmuType = {fmu_type})",
                M::info().model_identifier
            ));
            return std::ptr::null_mut();
        }
        let expected = model_guid::<M>();
        match string(guid) {
            Some(g) if g == expected => {}
            g => {
                logger.error(&format!("fmi2Instantiate: GUID {g:?} does not match this binary's {expected}: the model description and the binary differ"));
                return std::ptr::null_mut();
            }
        }
        let inst = Box::new(Instance::<M>::new(logger));
        inst.logger.event(&format!(
            "fmi2Instantiate: {} instantiated",
            M::info().model_identifier
        ));
        Box::into_raw(inst) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn free_instance<M: CoSimModel>(c: fmi2Component) {
    let Some(inst) = instance::<M>(c) else { return };
    if inst.state.bit() & st::NOT_IN_PROGRESS == 0 {
        inst.logger.error("fmi2FreeInstance: illegal call sequence");
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(Box::from_raw(c as *mut Instance<M>))
    }));
}

// ---- logging -------------------------------------------------------------------------------

pub unsafe fn set_debug_logging<M: CoSimModel>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2SetDebugLogging", st::ANY, |inst| {
        if n == 0 {
            inst.logger.set(on != 0, None)?;
            return Ok(OK);
        }
        let cats = slice(categories, n, "categories[]")?;
        let mut names = Vec::with_capacity(n);
        for (i, p) in cats.iter().enumerate() {
            names.push(string(*p).ok_or_else(|| format!("categories[{i}] is NULL or not UTF-8"))?);
        }
        inst.logger.set(on != 0, Some(&names))?;
        Ok(OK)
    })
}

// ---- initialisation, termination, reset ----------------------------------------------------------

pub unsafe fn setup_experiment<M: CoSimModel>(
    c: fmi2Component,
    tol_defined: fmi2Boolean,
    tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    call::<M>(c, "fmi2SetupExperiment", st::SETUP_EXPERIMENT, |inst| {
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not finite"));
        }
        if stop_defined != 0 && !(stop.is_finite() && stop >= start) {
            return Err(format!(
                "stopTime = {stop} must be finite and >= startTime = {start}"
            ));
        }
        if tol_defined != 0 && !(tol.is_finite() && tol > 0.0) {
            return Err(format!("tolerance = {tol} must be finite and > 0"));
        }
        inst.time = start;
        inst.start_time = start;
        inst.last_successful_time = start;
        inst.model
            .setup_experiment(start, (tol_defined != 0).then_some(tol));
        Ok(OK)
    })
}

pub unsafe fn enter_initialization_mode<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(
        c,
        "fmi2EnterInitializationMode",
        st::ENTER_INITIALIZATION,
        |inst| {
            inst.state = State::InitializationMode;
            Ok(OK)
        },
    )
}

pub unsafe fn exit_initialization_mode<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(
        c,
        "fmi2ExitInitializationMode",
        st::EXIT_INITIALIZATION,
        |inst| {
            inst.model.exit_initialization(inst.start_time)?;
            inst.dirty = true;
            inst.update();
            inst.state = State::StepComplete;
            inst.logger
                .event(&format!("initialised at t = {}", inst.time));
            Ok(OK)
        },
    )
}

pub unsafe fn terminate<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2Terminate", st::TERMINATE, |inst| {
        inst.state = State::Terminated;
        Ok(OK)
    })
}

pub unsafe fn reset<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, "fmi2Reset", st::NOT_IN_PROGRESS, |inst| {
        inst.model = M::new();
        inst.time = 0.0;
        inst.start_time = 0.0;
        inst.last_successful_time = 0.0;
        inst.dirty = true;
        inst.state = State::Instantiated;
        inst.logger.event("fmi2Reset: back to the start values");
        Ok(OK)
    })
}

// ---- getting and setting variables -----------------------------------------------------------------

fn lookup<M: CoSimModel>(
    vr: fmi2ValueReference,
) -> Result<&'static model_description::Variable<M>, String> {
    M::variables()
        .get(vr as usize)
        .ok_or_else(|| format!("unknown value reference {vr}"))
}

fn wrong_type<M>(v: &model_description::Variable<M>, vr: u32, wanted: &str) -> String {
    format!(
        "value reference {vr} ({}) is of type {}, not {wanted}",
        v.name,
        v.type_name()
    )
}

/// May `v` be set in `state`? Outputs and calculated values never; fixed parameters only
/// before initialisation ends; inputs and tunable parameters also between steps.
fn check_settable<M>(v: &model_description::Variable<M>, state: State) -> Result<(), String> {
    if !v.is_settable() {
        return Err(format!(
            "{} is {} and cannot be set",
            v.name,
            v.causality.as_str()
        ));
    }
    let before_init_end = matches!(state, State::Instantiated | State::InitializationMode);
    if !before_init_end && !v.is_settable_after_init() {
        return Err(format!(
            "{} is a {} parameter and cannot be set after initialisation",
            v.name,
            v.variability.as_str()
        ));
    }
    Ok(())
}

/// fmi2GetReal/Integer/Boolean: `read` gives the value of a variable of the wanted type, or
/// None for a variable of another type.
unsafe fn get_values<M: CoSimModel, T>(
    c: fmi2Component,
    name: &str,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut T,
    wanted: &str,
    read: impl Fn(&Kind<M>, &M) -> Option<T>,
) -> fmi2Status {
    call::<M>(c, name, st::GET, |inst| {
        let vr = slice(vr, n, "vr[]")?;
        let value = slice_mut(value, n, "value[]")?;
        inst.update();
        for (r, out) in vr.iter().zip(value.iter_mut()) {
            let v = lookup::<M>(*r)?;
            *out = read(&v.kind, &inst.model).ok_or_else(|| wrong_type(v, *r, wanted))?;
        }
        Ok(OK)
    })
}

pub unsafe fn get_real<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> fmi2Status {
    get_values::<M, _>(c, "fmi2GetReal", vr, n, value, "Real", |k, m| match k {
        Kind::Real(rv) => Some((rv.get)(m)),
        _ => None,
    })
}

pub unsafe fn get_integer<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_values::<M, _>(
        c,
        "fmi2GetInteger",
        vr,
        n,
        value,
        "Integer or Enumeration",
        |k, m| match k {
            Kind::Integer(iv) => Some((iv.get)(m)),
            _ => None,
        },
    )
}

pub unsafe fn get_boolean<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_values::<M, _>(
        c,
        "fmi2GetBoolean",
        vr,
        n,
        value,
        "Boolean",
        |k, m| match k {
            Kind::Boolean(bv) => Some((bv.get)(m) as fmi2Boolean),
            _ => None,
        },
    )
}

pub unsafe fn get_string<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2GetString", st::GET, |_inst| {
        let vr = slice(vr, n, "vr[]")?;
        let _ = slice_mut(value, n, "value[]")?;
        match vr.first() {
            None => Ok(OK),
            Some(r) => match lookup::<M>(*r) {
                Ok(v) => Err(wrong_type(v, *r, "String")),
                Err(e) => Err(e),
            },
        }
    })
}

/// Validates every value first, then writes them all: a refused call changes nothing.
unsafe fn set_values<M: CoSimModel, T: Copy>(
    inst: &mut Instance<M>,
    vr: &[fmi2ValueReference],
    value: &[T],
    check: impl Fn(&model_description::Variable<M>, u32, T) -> Result<Option<String>, String>,
    apply: impl Fn(&model_description::Variable<M>, &mut M, T),
) -> Res {
    let mut status = OK;
    for (r, x) in vr.iter().zip(value) {
        let v = lookup::<M>(*r)?;
        check_settable(v, inst.state)?;
        if let Some(w) = check(v, *r, *x)? {
            inst.logger.warning(&w);
            status = WARNING;
        }
    }
    for (r, x) in vr.iter().zip(value) {
        apply(lookup::<M>(*r)?, &mut inst.model, *x);
    }
    if !vr.is_empty() {
        inst.dirty = true;
    }
    Ok(status)
}

pub unsafe fn set_real<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> fmi2Status {
    call::<M>(c, "fmi2SetReal", st::SET_REAL, |inst| {
        let vr = slice(vr, n, "vr[]")?;
        let value = slice(value, n, "value[]")?;
        set_values(
            inst,
            vr,
            value,
            |v, r, x| {
                let Kind::Real(rv) = &v.kind else {
                    return Err(wrong_type(v, r, "Real"));
                };
                if !x.is_finite() {
                    return Err(format!("{} = {x} refused: not a finite number", v.name));
                }
                let out_of_range = rv.min.is_some_and(|m| x < m) || rv.max.is_some_and(|m| x > m);
                if out_of_range {
                    let range = format!(
                        "{}..{}",
                        rv.min.map_or("-inf".into(), |m| m.to_string()),
                        rv.max.map_or("inf".into(), |m| m.to_string())
                    );
                    if v.causality == Causality::Parameter {
                        return Err(format!("{} = {x} refused: outside {range}", v.name));
                    }
                    return Ok(Some(format!(
                        "fmi2SetReal: {} = {x} is outside {range}; the model saturates it",
                        v.name
                    )));
                }
                Ok(None)
            },
            |v, m, x| {
                if let Kind::Real(rv) = &v.kind {
                    if let Some(set) = rv.set {
                        set(m, x)
                    }
                }
            },
        )
    })
}

pub unsafe fn set_integer<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    call::<M>(c, "fmi2SetInteger", st::SET_OTHER, |inst| {
        let vr = slice(vr, n, "vr[]")?;
        let value = slice(value, n, "value[]")?;
        set_values(
            inst,
            vr,
            value,
            |v, r, x| {
                let Kind::Integer(iv) = &v.kind else {
                    return Err(wrong_type(v, r, "Integer or Enumeration"));
                };
                if let Some(e) = iv.enumeration {
                    let ty = M::info()
                        .enumerations
                        .iter()
                        .find(|t| t.name == e)
                        .ok_or_else(|| format!("{}: undeclared enumeration {e}", v.name))?;
                    if !ty.items.iter().any(|it| it.1 == x) {
                        let items: Vec<String> = ty
                            .items
                            .iter()
                            .map(|it| format!("{} = {}", it.1, it.0))
                            .collect();
                        return Err(format!(
                            "{} = {x} refused: not an item of {e} ({})",
                            v.name,
                            items.join(", ")
                        ));
                    }
                }
                if iv.min.is_some_and(|m| x < m) || iv.max.is_some_and(|m| x > m) {
                    return Err(format!(
                        "{} = {x} refused: outside {:?}..{:?}",
                        v.name, iv.min, iv.max
                    ));
                }
                Ok(None)
            },
            |v, m, x| {
                if let Kind::Integer(iv) = &v.kind {
                    if let Some(set) = iv.set {
                        set(m, x)
                    }
                }
            },
        )
    })
}

pub unsafe fn set_boolean<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, "fmi2SetBoolean", st::SET_OTHER, |inst| {
        let vr = slice(vr, n, "vr[]")?;
        let value = slice(value, n, "value[]")?;
        set_values(
            inst,
            vr,
            value,
            |v, r, _| match &v.kind {
                Kind::Boolean(_) => Ok(None),
                _ => Err(wrong_type(v, r, "Boolean")),
            },
            |v, m, x| {
                if let Kind::Boolean(bv) = &v.kind {
                    if let Some(set) = bv.set {
                        set(m, x != 0)
                    }
                }
            },
        )
    })
}

pub unsafe fn set_string<M: CoSimModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    call::<M>(c, "fmi2SetString", st::SET_OTHER, |_inst| {
        let vr = slice(vr, n, "vr[]")?;
        let _ = slice(value, n, "value[]")?;
        match vr.first() {
            None => Ok(OK),
            Some(r) => Err(match lookup::<M>(*r) {
                Ok(v) => wrong_type(v, *r, "String"),
                Err(e) => e,
            }),
        }
    })
}

// ---- FMU states -----------------------------------------------------------------------------------

unsafe fn own_state<'a, M: CoSimModel>(
    inst: &Instance<M>,
    s: fmi2FMUstate,
) -> Result<&'a mut FmuState<M>, String> {
    let p = s as *mut FmuState<M>;
    if p.is_null() {
        return Err("FMUstate is NULL".into());
    }
    if !inst.owns(p) || (*p).magic != STATE_MAGIC {
        return Err(
            "FMUstate is not a live state of this instance (freed, or from another instance)"
                .into(),
        );
    }
    Ok(&mut *p)
}

/// Stores `snap` in `*slot`: updates the state there if it is ours, else allocates one.
unsafe fn store_state<M: CoSimModel>(
    inst: &mut Instance<M>,
    slot: *mut fmi2FMUstate,
    snap: Snapshot<M>,
) -> Res {
    if slot.is_null() {
        return Err("FMUstate pointer is NULL".into());
    }
    let existing = *slot as *mut FmuState<M>;
    if existing.is_null() {
        let p = Box::into_raw(Box::new(FmuState {
            magic: STATE_MAGIC,
            snapshot: snap,
        }));
        inst.fmu_states.push(p);
        *slot = p as fmi2FMUstate;
    } else {
        own_state(inst, existing as fmi2FMUstate)?.snapshot = snap;
    }
    Ok(OK)
}

pub unsafe fn get_fmu_state<M: CoSimModel>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2GetFMUstate", st::NOT_IN_PROGRESS, |inst| {
        let snap = inst.snapshot();
        store_state(inst, s, snap)
    })
}

pub unsafe fn set_fmu_state<M: CoSimModel>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2SetFMUstate", st::NOT_IN_PROGRESS, |inst| {
        let snap = own_state(inst, s)?.snapshot.clone();
        inst.restore(&snap);
        inst.logger
            .event(&format!("fmi2SetFMUstate: restored to t = {}", inst.time));
        Ok(OK)
    })
}

pub unsafe fn free_fmu_state<M: CoSimModel>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    call::<M>(c, "fmi2FreeFMUstate", st::NOT_IN_PROGRESS, |inst| {
        if s.is_null() {
            return Err("FMUstate pointer is NULL".into());
        }
        if (*s).is_null() {
            return Ok(OK);
        }
        let p = own_state(inst, *s)? as *mut FmuState<M>;
        inst.fmu_states.retain(|q| *q != p);
        (*p).magic = 0;
        drop(Box::from_raw(p));
        *s = std::ptr::null_mut();
        Ok(OK)
    })
}

pub unsafe fn serialized_fmu_state_size<M: CoSimModel>(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call::<M>(
        c,
        "fmi2SerializedFMUstateSize",
        st::NOT_IN_PROGRESS,
        |inst| {
            if size.is_null() {
                return Err("size is NULL".into());
            }
            let bytes = fmu_state::encode(&own_state(inst, s)?.snapshot, model_guid::<M>())?;
            *size = bytes.len();
            Ok(OK)
        },
    )
}

pub unsafe fn serialize_fmu_state<M: CoSimModel>(
    c: fmi2Component,
    s: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call::<M>(c, "fmi2SerializeFMUstate", st::NOT_IN_PROGRESS, |inst| {
        let bytes = fmu_state::encode(&own_state(inst, s)?.snapshot, model_guid::<M>())?;
        if size < bytes.len() {
            return Err(format!("size = {size} is smaller than the serialized state ({} bytes, from fmi2SerializedFMUstateSize)", bytes.len()));
        }
        let out = slice_mut(out as *mut u8, bytes.len(), "serializedState[]")?;
        out.copy_from_slice(&bytes);
        Ok(OK)
    })
}

pub unsafe fn deserialize_fmu_state<M: CoSimModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M>(c, "fmi2DeSerializeFMUstate", st::NOT_IN_PROGRESS, |inst| {
        let bytes = slice(bytes as *const u8, size, "serializedState[]")?;
        let snap: Snapshot<M> = fmu_state::decode(bytes, model_guid::<M>())?;
        within_declared_ranges(&snap.model)?;
        snap.model.check_state()?;
        store_state(inst, s, snap)
    })
}

/// Every parameter of a restored model within the range its declaration gives, as
/// fmi2SetReal/Integer would have required.
fn within_declared_ranges<M: CoSimModel>(m: &M) -> Result<(), String> {
    for v in M::variables()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let ok = match &v.kind {
            Kind::Real(r) => {
                let x = (r.get)(m);
                x.is_finite() && r.min.is_none_or(|lo| x >= lo) && r.max.is_none_or(|hi| x <= hi)
            }
            Kind::Integer(i) => {
                let x = (i.get)(m);
                let in_type = i.enumeration.is_none_or(|e| {
                    M::info()
                        .enumerations
                        .iter()
                        .any(|t| t.name == e && t.items.iter().any(|it| it.1 == x))
                });
                in_type && i.min.is_none_or(|lo| x >= lo) && i.max.is_none_or(|hi| x <= hi)
            }
            Kind::Boolean(_) => true,
        };
        if !ok {
            return Err(format!(
                "serialized FMU state holds {} outside its declared range",
                v.name
            ));
        }
    }
    Ok(())
}

// ---- unsupported capabilities -----------------------------------------------------------------------

pub unsafe fn get_directional_derivative<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(
        c,
        "fmi2GetDirectionalDerivative",
        st::DIRECTIONAL_DERIVATIVE,
        |_| Err("not supported (providesDirectionalDerivative = false)".into()),
    )
}

pub unsafe fn set_real_input_derivatives<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(
        c,
        "fmi2SetRealInputDerivatives",
        st::SET_INPUT_DERIVATIVES,
        |_| {
            Err("not supported (canInterpolateInputs = false): inputs are held constant over a step".into())
        },
    )
}

pub unsafe fn get_real_output_derivatives<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    call::<M>(
        c,
        "fmi2GetRealOutputDerivatives",
        st::GET_OUTPUT_DERIVATIVES,
        |_| Err("not supported (maxOutputDerivativeOrder = 0)".into()),
    )
}

pub unsafe fn cancel_step<M: CoSimModel>(c: fmi2Component) -> fmi2Status {
    // Steps are synchronous, so the instance is never in StepInProgress: always refused.
    call::<M>(c, "fmi2CancelStep", st::CANCEL_STEP, |_| {
        Err("no asynchronous step to cancel".into())
    })
}

// ---- stepping -----------------------------------------------------------------------------------------

pub unsafe fn do_step<M: CoSimModel>(
    c: fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, "fmi2DoStep", st::DO_STEP, |inst| {
        if !t.is_finite() || !h.is_finite() {
            return Err(format!(
                "currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite"
            ));
        }
        if h <= 0.0 {
            return Err(format!(
                "communicationStepSize = {h} refused: it must be > 0"
            ));
        }
        // The master's clock must agree with ours (a restored FMU state sets ours).
        if (t - inst.time).abs() > 1e-9 * inst.time.abs().max(1.0) {
            return Err(format!(
                "currentCommunicationPoint = {t} but the FMU is at t = {}",
                inst.time
            ));
        }
        inst.update();
        match inst.model.do_step(inst.time, h) {
            Ok(()) => {
                inst.time = t + h;
                inst.last_successful_time = inst.time;
                Ok(OK)
            }
            Err(msg) => {
                inst.state = State::Error;
                Err(format!("step from t = {t} with h = {h} failed: {msg}"))
            }
        }
    })
}

/// The fmi2Get*Status functions: `answer` gives the value of a status kind, or the warning
/// that goes with fmi2Discard when the kind has no value of this type.
unsafe fn status<M: CoSimModel, T>(
    c: fmi2Component,
    name: &str,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>) -> Result<T, String>,
) -> fmi2Status {
    call::<M>(c, name, st::GET_STATUS, |inst| {
        if value.is_null() {
            return Err("value is NULL".into());
        }
        match answer(inst) {
            Ok(v) => {
                *value = v;
                Ok(OK)
            }
            Err(why) => {
                inst.logger.warning(&format!("{name}: {why}"));
                Ok(DISCARD)
            }
        }
    })
}

pub unsafe fn get_status<M: CoSimModel>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    status::<M, _>(c, "fmi2GetStatus", value, |_| {
        Err("no status kind applies: doStep is synchronous and never returns fmi2Pending".into())
    })
}

pub unsafe fn get_real_status<M: CoSimModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut f64,
) -> fmi2Status {
    status::<M, _>(c, "fmi2GetRealStatus", value, |inst| {
        if kind == fmi2StatusKind_fmi2LastSuccessfulTime {
            Ok(inst.last_successful_time)
        } else {
            Err(format!(
                "status kind {kind} has no Real value (only fmi2LastSuccessfulTime)"
            ))
        }
    })
}

pub unsafe fn get_integer_status<M: CoSimModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    status::<M, _>(c, "fmi2GetIntegerStatus", value, |_| {
        Err(format!("status kind {kind} has no Integer value"))
    })
}

pub unsafe fn get_boolean_status<M: CoSimModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    status::<M, _>(c, "fmi2GetBooleanStatus", value, |_| {
        if kind == fmi2StatusKind_fmi2Terminated {
            Ok(0) // the model never asks the master to stop
        } else {
            Err(format!(
                "status kind {kind} has no Boolean value (only fmi2Terminated)"
            ))
        }
    })
}

pub unsafe fn get_string_status<M: CoSimModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    status::<M, _>(c, "fmi2GetStringStatus", value, |_| {
        Err(format!(
            "status kind {kind} has no String value: no step is pending"
        ))
    })
}
