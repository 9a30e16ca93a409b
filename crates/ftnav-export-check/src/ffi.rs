//! The one place with unsafe code: loading a compiled C policy (a shared library) with
//! `dlopen` and calling its `ftnav_reset` / `ftnav_step` through `extern "C"`.
//!
//! Safety rests on three facts checked elsewhere: the library is compiled by
//! [`crate::compile::host_library`] from the generated files (so the symbols have the
//! signatures of `ftnav_policy.h`), [`CObservation`] and [`CCommand`] have the C structs'
//! layout (`#[repr(C)]`, same field types and order), and the state buffer is at least
//! `ftnav_state_size()` bytes, 8-byte aligned.

use ftnav_sim::sensor::N_SENSORS;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::sync::Arc;

/// `ftnav_observation` of the generated header.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CObservation {
    /// Ranges in metres: right, front, left.
    pub ranges_m: [f32; N_SENSORS],
    /// Working mask: right, front, left.
    pub working: [u8; N_SENSORS],
    /// Encoder speeds (left, right), motor units.
    pub encoders: [f32; 2],
    /// Compass heading, radians.
    pub compass: f32,
}

/// `ftnav_command` of the generated header.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CCommand {
    /// Left wheel, motor units.
    pub left: i16,
    /// Right wheel, motor units.
    pub right: i16,
    /// How long to hold it, ms.
    pub hold_ms: u16,
    /// 0 = movement, 1 = perception move.
    pub kind: u8,
    /// Distance of the decision from a boundary.
    pub margin: f32,
}

const RTLD_NOW: c_int = 2;

extern "C" {
    fn dlopen(filename: *const c_char, flag: c_int) -> *mut c_void;
    fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
    fn dlerror() -> *mut c_char;
}

type ResetFn = unsafe extern "C" fn(*mut c_void);
type StepFn = unsafe extern "C" fn(*mut c_void, *const CObservation, *mut CCommand);
type SizeFn = unsafe extern "C" fn() -> usize;

/// A loaded policy library. It stays loaded for the life of the process.
#[derive(Debug)]
pub struct CLibrary {
    reset: ResetFn,
    step: StepFn,
    state_words: usize,
    /// `FTNAV_CALLS_PER_STEP`: more than one for a policy that makes perception moves.
    pub calls_per_step: usize,
}

// SAFETY: the library's functions touch only the state buffer passed to them (the
// generated C has no writable globals), so calling them from any thread is sound.
unsafe impl Send for CLibrary {}
// SAFETY: as above; `CLibrary` holds only function pointers.
unsafe impl Sync for CLibrary {}

fn last_error() -> String {
    // SAFETY: dlerror returns null or a valid C string owned by libdl.
    unsafe {
        let e = dlerror();
        if e.is_null() {
            "unknown dlopen error".into()
        } else {
            CStr::from_ptr(e).to_string_lossy().into_owned()
        }
    }
}

/// Opens the library at `path` and returns a lookup of its symbols by name.
fn open_library(path: &Path) -> Result<impl Fn(&str) -> Result<*mut c_void, String>, String> {
    let c_path = CString::new(path.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
    // SAFETY: a valid NUL-terminated path; the library has no constructors.
    let handle = unsafe { dlopen(c_path.as_ptr(), RTLD_NOW) };
    if handle.is_null() {
        return Err(last_error());
    }
    Ok(move |name: &str| -> Result<*mut c_void, String> {
        let c_name = CString::new(name).expect("no NUL in symbol names");
        // SAFETY: a live handle (libraries stay loaded) and a valid symbol name.
        let p = unsafe { dlsym(handle, c_name.as_ptr()) };
        if p.is_null() {
            Err(format!("{name}: {}", last_error()))
        } else {
            Ok(p)
        }
    })
}

impl CLibrary {
    /// Loads a shared library built from the generated files plus the size shim
    /// ([`crate::compile::SHIM`]).
    pub fn load(path: &Path) -> Result<Arc<Self>, String> {
        let sym = open_library(path)?;
        // SAFETY: the symbols are the generated functions, whose C signatures are the
        // function-pointer types above.
        let (reset, step, size, calls) = unsafe {
            (
                std::mem::transmute::<*mut c_void, ResetFn>(sym("ftnav_reset")?),
                std::mem::transmute::<*mut c_void, StepFn>(sym("ftnav_step")?),
                std::mem::transmute::<*mut c_void, SizeFn>(sym("ftnav_state_size")?),
                std::mem::transmute::<*mut c_void, SizeFn>(sym("ftnav_calls_per_step")?),
            )
        };
        // SAFETY: the size functions take nothing and return a constant.
        let (bytes, calls_per_step) = unsafe { (size(), calls()) };
        Ok(Arc::new(CLibrary {
            reset,
            step,
            state_words: bytes.div_ceil(8),
            calls_per_step,
        }))
    }
}

/// One caller-owned `ftnav_state` and the library that runs it.
#[derive(Clone, Debug)]
pub struct CPolicyState {
    lib: Arc<CLibrary>,
    state: Vec<u64>,
}

impl CPolicyState {
    /// The library.
    pub fn library(&self) -> &CLibrary {
        &self.lib
    }

    /// A fresh, reset state.
    pub fn new(lib: Arc<CLibrary>) -> Self {
        let mut s = CPolicyState {
            state: vec![0; lib.state_words.max(1)],
            lib,
        };
        s.reset();
        s
    }

    /// `ftnav_reset`.
    pub fn reset(&mut self) {
        // SAFETY: the buffer is large enough and 8-byte aligned (see the module docs).
        unsafe { (self.lib.reset)(self.state.as_mut_ptr().cast()) }
    }

    /// `ftnav_step`.
    pub fn step(&mut self, obs: &CObservation) -> CCommand {
        let mut out = CCommand::default();
        // SAFETY: as in `reset`; `obs` and `out` have the C layout.
        unsafe { (self.lib.step)(self.state.as_mut_ptr().cast(), obs, &mut out) };
        out
    }
}

type FloatFn = unsafe extern "C" fn(f32) -> f32;

/// A `float f(float)` function of a loaded library (used to measure the generated tanh).
#[derive(Clone, Copy, Debug)]
pub struct CFloatFn(FloatFn);

impl CFloatFn {
    /// Loads `name` from the library at `path`; it must have the C type `float (float)`.
    pub fn load(path: &Path, name: &str) -> Result<Self, String> {
        let p = open_library(path)?(name)?;
        // SAFETY: the caller names a function of C type `float (float)`.
        Ok(CFloatFn(unsafe {
            std::mem::transmute::<*mut c_void, FloatFn>(p)
        }))
    }

    /// Calls it.
    pub fn call(&self, x: f32) -> f32 {
        // SAFETY: a pure function of one float.
        unsafe { (self.0)(x) }
    }
}

type DetectorResetFn = unsafe extern "C" fn(*mut c_void);
type DetectorUpdateFn = unsafe extern "C" fn(*mut c_void, *const u32, i16, i16, u32, *mut u8);
type DetectorCrossCheckFn = unsafe extern "C" fn(
    *mut c_void,
    *const CSnapshot,
    *const CSnapshot,
    *const CSnapshot,
    *mut u8,
);

/// `ftnav_snapshot`: readings (mm) and compass (mrad) at one moment of a self-test.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct CSnapshot {
    /// Right, front, left, millimetres.
    pub readings_mm: [u32; N_SENSORS],
    /// Milliradians.
    pub heading_mrad: i16,
}

impl From<ftnav_sim::detect::Snapshot> for CSnapshot {
    fn from(s: ftnav_sim::detect::Snapshot) -> Self {
        CSnapshot {
            readings_mm: s.readings_mm,
            heading_mrad: s.heading_mrad as i16,
        }
    }
}

/// The generated online fault detector (`ftnav_detector_reset`, `ftnav_detector_update`,
/// `ftnav_detector_cross_check`) with its own caller-owned state.
#[derive(Debug)]
pub struct CDetector {
    reset: DetectorResetFn,
    update: DetectorUpdateFn,
    cross_check: DetectorCrossCheckFn,
    state: Vec<u64>,
}

// SAFETY: the functions touch only the state buffer passed to them.
unsafe impl Send for CDetector {}

impl CDetector {
    /// Loads the detector from a library built by [`crate::compile::host_library`]; its
    /// state is `ftnav_detector_size()` bytes (from the shim).
    pub fn load(path: &Path) -> Result<Self, String> {
        let sym = open_library(path)?;
        // SAFETY: the symbols are the generated functions, whose C signatures are the
        // function-pointer types above (and the shim's size function).
        let (reset, update, cross_check, size) = unsafe {
            (
                std::mem::transmute::<*mut c_void, DetectorResetFn>(sym("ftnav_detector_reset")?),
                std::mem::transmute::<*mut c_void, DetectorUpdateFn>(sym("ftnav_detector_update")?),
                std::mem::transmute::<*mut c_void, DetectorCrossCheckFn>(sym(
                    "ftnav_detector_cross_check",
                )?),
                std::mem::transmute::<*mut c_void, SizeFn>(sym("ftnav_detector_size")?),
            )
        };
        // SAFETY: `ftnav_detector_size` takes nothing and returns sizeof(ftnav_detector).
        let bytes = unsafe { size() };
        let mut d = CDetector {
            reset,
            update,
            cross_check,
            state: vec![0; bytes.div_ceil(8).max(1)],
        };
        d.reset_state();
        Ok(d)
    }

    /// `ftnav_detector_reset`.
    pub fn reset_state(&mut self) {
        // SAFETY: the buffer holds at least sizeof(ftnav_detector) bytes, 8-byte aligned.
        unsafe { (self.reset)(self.state.as_mut_ptr().cast()) }
    }

    /// `ftnav_detector_update`: ξ̂ after one reading.
    pub fn update(
        &mut self,
        readings_mm: [u32; N_SENSORS],
        left: i16,
        right: i16,
        held_ms: u32,
    ) -> [u8; N_SENSORS] {
        let mut trusted = [0u8; N_SENSORS];
        // SAFETY: as in `reset_state`; the arrays have three elements, as the C expects.
        unsafe {
            (self.update)(
                self.state.as_mut_ptr().cast(),
                readings_mm.as_ptr(),
                left,
                right,
                held_ms,
                trusted.as_mut_ptr(),
            )
        };
        trusted
    }

    /// `ftnav_detector_cross_check`: ξ̂ after a self-test's three snapshots.
    pub fn cross_check(
        &mut self,
        before: CSnapshot,
        turned: CSnapshot,
        after: CSnapshot,
    ) -> [u8; N_SENSORS] {
        let mut trusted = [0u8; N_SENSORS];
        // SAFETY: as in `reset_state`; the snapshots are `ftnav_snapshot`s (repr(C)).
        unsafe {
            (self.cross_check)(
                self.state.as_mut_ptr().cast(),
                &before,
                &turned,
                &after,
                trusted.as_mut_ptr(),
            )
        };
        trusted
    }
}

type TrimResetFn = unsafe extern "C" fn(*mut c_void);
type TrimCommandFn = unsafe extern "C" fn(*const c_void, i16, i16, *mut i16);
type TrimLearnFn = unsafe extern "C" fn(*mut c_void, *const i16, *const i16);

/// The generated wheel trim (`ftnav_trim_reset`, `ftnav_trim_command`, `ftnav_trim_learn`)
/// with its own caller-owned state.
#[derive(Debug)]
pub struct CTrim {
    reset: TrimResetFn,
    command: TrimCommandFn,
    learn: TrimLearnFn,
    state: Vec<u64>,
}

// SAFETY: the functions touch only the state buffer passed to them.
unsafe impl Send for CTrim {}

impl CTrim {
    /// Loads the trim from a library built by [`crate::compile::host_library`]; its state
    /// is `ftnav_trim_size()` bytes (from the shim).
    pub fn load(path: &Path) -> Result<Self, String> {
        let sym = open_library(path)?;
        // SAFETY: the symbols are the generated functions, whose C signatures are the
        // function-pointer types above (and the shim's size function).
        let (reset, command, learn, size) = unsafe {
            (
                std::mem::transmute::<*mut c_void, TrimResetFn>(sym("ftnav_trim_reset")?),
                std::mem::transmute::<*mut c_void, TrimCommandFn>(sym("ftnav_trim_command")?),
                std::mem::transmute::<*mut c_void, TrimLearnFn>(sym("ftnav_trim_learn")?),
                std::mem::transmute::<*mut c_void, SizeFn>(sym("ftnav_trim_size")?),
            )
        };
        // SAFETY: `ftnav_trim_size` takes nothing and returns sizeof(ftnav_trim).
        let bytes = unsafe { size() };
        let mut t = CTrim {
            reset,
            command,
            learn,
            state: vec![0; bytes.div_ceil(8).max(1)],
        };
        t.reset_state();
        Ok(t)
    }

    /// `ftnav_trim_reset`.
    pub fn reset_state(&mut self) {
        // SAFETY: the buffer holds at least sizeof(ftnav_trim) bytes, 8-byte aligned.
        unsafe { (self.reset)(self.state.as_mut_ptr().cast()) }
    }

    /// `ftnav_trim_command`: the command to send for (left, right).
    pub fn command(&self, left: i16, right: i16) -> [i16; 2] {
        let mut sent = [0i16; 2];
        // SAFETY: as in `reset_state`; `sent` has the two elements the C writes.
        unsafe { (self.command)(self.state.as_ptr().cast(), left, right, sent.as_mut_ptr()) };
        sent
    }

    /// `ftnav_trim_learn`: one move's command sent and encoder speeds.
    pub fn learn(&mut self, sent: [i16; 2], encoders: [i16; 2]) {
        // SAFETY: as in `reset_state`; both arrays have the two elements the C reads.
        unsafe {
            (self.learn)(
                self.state.as_mut_ptr().cast(),
                sent.as_ptr(),
                encoders.as_ptr(),
            )
        };
    }
}
