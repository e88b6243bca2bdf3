//! The FMI 2.0 co-simulation C API of an FMU's shared library (FMI 2.0, sections 2.1 and
//! 4.2), called through `libloading`: one [`Instance`] per case.

use libloading::Library;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fmt;
use std::path::Path;
use std::sync::Arc;

type Component = *mut c_void;
type Status = c_int;

/// `fmi2CallbackLogger`. The standard's is variadic; the message is printed as the
/// FMU formats it, without its arguments, which a non-variadic callee cannot read.
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char);

/// `fmi2CallbackFunctions`.
#[repr(C)]
struct Callbacks {
    logger: Logger,
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    component_environment: *mut c_void,
}

unsafe extern "C" fn logger(
    _env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings (FMI 2.0, 2.1.5)
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    eprintln!(
        "[{} {} {}] {}",
        text(instance),
        status_name(status),
        text(category),
        text(message)
    );
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc is what the standard asks allocateMemory to be
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: p came from `allocate` (the FMU frees only what it allocated)
    unsafe { libc::free(p) }
}

static CALLBACKS: Callbacks = Callbacks {
    logger,
    allocate_memory: allocate,
    free_memory: free,
    step_finished: std::ptr::null(),
    component_environment: std::ptr::null_mut(),
};

// SAFETY: the callbacks are plain functions and null pointers, never written
unsafe impl Sync for Callbacks {}

fn status_name(s: Status) -> &'static str {
    match s {
        0 => "fmi2OK",
        1 => "fmi2Warning",
        2 => "fmi2Discard",
        3 => "fmi2Error",
        4 => "fmi2Fatal",
        5 => "fmi2Pending",
        _ => "an unknown status",
    }
}

/// A call into the FMU that did not return `fmi2OK` or `fmi2Warning`.
#[derive(Clone, Debug, PartialEq)]
pub struct CallError {
    /// The function called.
    pub function: &'static str,
    /// What it returned.
    pub status: &'static str,
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the FMU's {} returned {}", self.function, self.status)
    }
}

fn check(function: &'static str, status: Status) -> Result<(), CallError> {
    match status {
        0 | 1 => Ok(()),
        s => Err(CallError {
            function,
            status: status_name(s),
        }),
    }
}

/// Why an FMU's shared library cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadError(pub String);

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// The functions of the API the testbench calls.
struct Api {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Component,
    free_instance: unsafe extern "C" fn(Component),
    setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    enter_initialization: unsafe extern "C" fn(Component) -> Status,
    exit_initialization: unsafe extern "C" fn(Component) -> Status,
    terminate: unsafe extern "C" fn(Component) -> Status,
    reset: unsafe extern "C" fn(Component) -> Status,
    set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status,
    get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status,
    do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
}

/// An FMU's shared library, loaded.
pub struct Binary {
    api: Api,
    guid: CString,
    resources: CString,
    _library: Library,
}

/// Why the library did not load: libloading's message is "dlopen failed", the system's
/// reason its source; a library that expects a Python interpreter in the process (as
/// PythonFMU's do on Linux) is told how to give it one.
fn load_failure(e: &libloading::Error) -> String {
    let why = std::error::Error::source(e).map_or(String::new(), |s| s.to_string());
    let python = ["undefined symbol: _Py", "undefined symbol: Py"];
    let hint = if python.iter().any(|p| why.contains(p)) {
        "; the FMU expects a Python interpreter in the process (PythonFMU's FMUs do): start \
         testbench with LD_PRELOAD set to Python's shared library (python3 -c \"import \
         sysconfig as s; print(s.get_config_var('LIBDIR') + '/' + \
         s.get_config_var('LDLIBRARY'))\" names it)"
    } else {
        ""
    };
    format!("{e}: {why}{hint}")
}

impl Binary {
    /// Loads the library at `path`; `guid` is the model description's, `resources` the
    /// unpacked FMU's `resources` folder.
    pub fn load(path: &Path, guid: &str, resources: &Path) -> Result<Arc<Self>, LoadError> {
        // SAFETY: loading an FMU runs its initialisers: foreign code the user chose to
        // run (in a host process of its own unless the scenario says `isolated: false`)
        let library = unsafe { Library::new(path) }.map_err(|e| LoadError(load_failure(&e)))?;
        macro_rules! symbol {
            ($name:literal) => {
                // SAFETY: the symbol has the type FMI 2.0 gives it (fmi2Functions.h)
                *unsafe { library.get(concat!($name, "\0").as_bytes()) }.map_err(|_| {
                    LoadError(format!("{} does not export {}", path.display(), $name))
                })?
            };
        }
        let api = Api {
            instantiate: symbol!("fmi2Instantiate"),
            free_instance: symbol!("fmi2FreeInstance"),
            setup_experiment: symbol!("fmi2SetupExperiment"),
            enter_initialization: symbol!("fmi2EnterInitializationMode"),
            exit_initialization: symbol!("fmi2ExitInitializationMode"),
            terminate: symbol!("fmi2Terminate"),
            reset: symbol!("fmi2Reset"),
            set_real: symbol!("fmi2SetReal"),
            get_real: symbol!("fmi2GetReal"),
            do_step: symbol!("fmi2DoStep"),
        };
        let c = |s: String| CString::new(s).map_err(|e| LoadError(e.to_string()));
        Ok(Arc::new(Self {
            api,
            guid: c(guid.to_string())?,
            resources: c(format!("file://{}", resources.display()))?,
            _library: library,
        }))
    }
}

/// One co-simulation instance of an FMU.
pub struct Instance {
    binary: Arc<Binary>,
    component: Component,
    /// Whether it is initialised (and must be terminated before it is freed or reset).
    initialised: bool,
}

// SAFETY: an instance is used by one thread at a time (FMI 2.0 allows an instance to
// move between threads as long as its calls do not overlap)
unsafe impl Send for Instance {}

impl Instance {
    /// `fmi2Instantiate` as a co-simulation slave called `name`.
    pub fn new(binary: &Arc<Binary>, name: &str) -> Result<Self, CallError> {
        let name = CString::new(name).unwrap_or_default();
        // SAFETY: every pointer outlives the call; CALLBACKS is static, as the FMU may
        // keep it for the instance's life
        let component = unsafe {
            (binary.api.instantiate)(
                name.as_ptr(),
                1, // fmi2CoSimulation
                binary.guid.as_ptr(),
                binary.resources.as_ptr(),
                &CALLBACKS,
                0,
                0,
            )
        };
        if component.is_null() {
            return Err(CallError {
                function: "fmi2Instantiate",
                status: "no instance",
            });
        }
        Ok(Self {
            binary: Arc::clone(binary),
            component,
            initialised: false,
        })
    }

    /// Sets `values` of the variables `refs`.
    pub fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), CallError> {
        debug_assert_eq!(refs.len(), values.len());
        // SAFETY: both slices have refs.len() elements
        let s = unsafe {
            (self.binary.api.set_real)(self.component, refs.as_ptr(), refs.len(), values.as_ptr())
        };
        check("fmi2SetReal", s)
    }

    /// Reads the variables `refs` into `values`.
    pub fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        debug_assert_eq!(refs.len(), values.len());
        // SAFETY: both slices have refs.len() elements
        let s = unsafe {
            (self.binary.api.get_real)(
                self.component,
                refs.as_ptr(),
                refs.len(),
                values.as_mut_ptr(),
            )
        };
        check("fmi2GetReal", s)
    }

    /// `fmi2SetupExperiment` from time 0, then initialisation mode with `parameters` set
    /// in it, then out of it: ready for the first step.
    pub fn initialise(&mut self, parameters: (&[u32], &[f64])) -> Result<(), CallError> {
        let binary = Arc::clone(&self.binary);
        let api = &binary.api;
        // SAFETY: a live component
        unsafe {
            check(
                "fmi2SetupExperiment",
                (api.setup_experiment)(self.component, 0, 0.0, 0.0, 0, 0.0),
            )?;
            self.set_real(parameters.0, parameters.1)?;
            check(
                "fmi2EnterInitializationMode",
                (api.enter_initialization)(self.component),
            )?;
            check(
                "fmi2ExitInitializationMode",
                (api.exit_initialization)(self.component),
            )?;
        }
        self.initialised = true;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after instantiation.
    pub fn reset(&mut self) -> Result<(), CallError> {
        self.terminate();
        // SAFETY: a live component
        check("fmi2Reset", unsafe {
            (self.binary.api.reset)(self.component)
        })
    }

    /// `fmi2DoStep` from `t` over `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        // SAFETY: a live, initialised component
        check("fmi2DoStep", unsafe {
            (self.binary.api.do_step)(self.component, t, h, 1)
        })
    }

    fn terminate(&mut self) {
        if std::mem::take(&mut self.initialised) {
            // SAFETY: a live, initialised component; its status no longer matters
            unsafe { (self.binary.api.terminate)(self.component) };
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.terminate();
        // SAFETY: a live component, never used again
        unsafe { (self.binary.api.free_instance)(self.component) };
    }
}
