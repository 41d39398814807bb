//! The one module of `motion` with `unsafe`: a safe, owning wrapper over the `ompl-sys` shim.
//!
//! Soundness rests on three rules:
//! - [`Problem`] owns the shim handle (`NonNull`, freed in `Drop`) and every callback the shim
//!   holds a pointer to, so no callback outlives its closure and no closure is freed while the
//!   handle can still call it (the handle is freed first, in `Drop`);
//! - every shim call gets a message buffer and returns a status: C++ exceptions never cross the
//!   boundary (the shim catches them all);
//! - every trampoline called from C++ runs the Rust closure under `catch_unwind`; a panic is
//!   recorded, reported to OMPL as "abort" and turned into an error by [`Problem::solve`].
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{self, AssertUnwindSafe};
use std::ptr::NonNull;
use std::sync::Mutex;
use std::sync::Once;
use std::sync::atomic::{AtomicU64, Ordering};

use ompl_sys as sys;

use crate::error::ShimStatus;

/// Size of the message buffer handed to every shim call.
const MSG_LEN: usize = 1024;

/// A failed shim call: its status and OMPL's (or the shim's) message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ShimFailure {
    pub status: ShimStatus,
    pub message: String,
}

type ShimResult<T> = Result<T, ShimFailure>;

/// Calls a shim function with a fresh message buffer and maps its status.
fn call(f: impl FnOnce(*mut c_char, usize) -> c_int) -> ShimResult<()> {
    let mut msg = [0 as c_char; MSG_LEN];
    let status = f(msg.as_mut_ptr(), MSG_LEN);
    if status == sys::OMPL_SHIM_OK {
        return Ok(());
    }
    // SAFETY: the shim always NUL-terminates within `MSG_LEN` (or leaves the zeroed buffer).
    let message = unsafe { CStr::from_ptr(msg.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    Err(ShimFailure {
        status: ShimStatus::from_code(status),
        message,
    })
}

fn cstring(s: &str) -> ShimResult<CString> {
    CString::new(s).map_err(|_| ShimFailure {
        status: ShimStatus::BadArgument,
        message: format!("{s:?} contains a NUL byte"),
    })
}

/// OMPL's version (major, minor, patch), from its version macros.
pub(crate) fn ompl_version() -> (i32, i32, i32) {
    let (mut major, mut minor, mut patch) = (0, 0, 0);
    // SAFETY: the shim writes three ints through valid, exclusive pointers.
    unsafe { sys::ompl_shim_version(&mut major, &mut minor, &mut patch) };
    (major, minor, patch)
}

/// Reads a static C string array of the shim (`count` entries from `get`).
fn static_strings(count: usize, get: impl Fn(usize) -> *const c_char) -> Vec<String> {
    (0..count)
        .filter_map(|i| {
            let p = get(i);
            // SAFETY: the shim returns null or a pointer to a static NUL-terminated string.
            (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        })
        .collect()
}

/// Names of the planners the shim can construct, in registry order.
pub(crate) fn planner_names() -> Vec<String> {
    // SAFETY: plain getters over the shim's static registry; they catch every exception.
    let count = unsafe { sys::ompl_shim_planner_count() };
    // SAFETY: as above; indices are below `count`.
    static_strings(count, |i| unsafe { sys::ompl_shim_planner_name(i) })
}

/// Planners of OMPL that the shim cannot construct from a space alone, with the reason.
pub(crate) fn unsupported_planners() -> Vec<(String, String)> {
    // SAFETY: plain getters over a static table.
    let count = unsafe { sys::ompl_shim_unsupported_planner_count() };
    // SAFETY: as above; indices are below `count`.
    let names = static_strings(count, |i| unsafe {
        sys::ompl_shim_unsupported_planner_name(i)
    });
    // SAFETY: as above.
    let reasons = static_strings(count, |i| unsafe {
        sys::ompl_shim_unsupported_planner_reason(i)
    });
    names.into_iter().zip(reasons).collect()
}

/// Routes OMPL's console output to `tracing` (once per process). Without this OMPL prints to
/// stdout, which would corrupt `--json` output.
fn install_log_handler() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: `log_trampoline` is a valid `extern "C"` function for the whole process and
        // never unwinds; the level is one of the shim's constants.
        let r = call(|m, l| unsafe {
            sys::ompl_shim_set_log_handler(Some(log_trampoline), sys::OMPL_SHIM_LOG_INFO, m, l)
        });
        if let Err(e) = r {
            tracing::warn!("cannot route OMPL's log output: {}", e.message);
        }
    });
}

extern "C" fn log_trampoline(level: c_int, text: *const c_char, file: *const c_char, line: c_int) {
    let _ = panic::catch_unwind(|| {
        let read = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: OMPL passes NUL-terminated strings valid for this call.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let (text, file) = (read(text), read(file));
        match level {
            l if l >= sys::OMPL_SHIM_LOG_ERROR => {
                tracing::error!(target: "ompl", %file, line, "{text}")
            }
            l if l == sys::OMPL_SHIM_LOG_WARN => {
                tracing::warn!(target: "ompl", %file, line, "{text}")
            }
            l if l == sys::OMPL_SHIM_LOG_INFO => tracing::info!(target: "ompl", "{text}"),
            _ => tracing::debug!(target: "ompl", %file, line, "{text}"),
        }
    });
}

// ---- callbacks ---------------------------------------------------------------------------------

/// What a motion check reports for the segment `a -> b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionCheck {
    /// The whole segment is valid.
    Valid,
    /// The segment is invalid; it is known valid up to this fraction in `[0, 1)`.
    Invalid {
        /// Fraction of the segment, from `a`, up to which it is valid.
        last_valid: f64,
    },
}

type StateFn = dyn Fn(&[f64]) -> bool + Send + Sync;
/// Whether the caller of a motion check reads `last_valid` of an invalid edge (OMPL's
/// `checkMotion` with or without its `lastValid` argument). When it does not, a validator may
/// stop at the first invalid state it finds, wherever on the edge that is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LastValid {
    /// `last_valid` is read: it must be a fraction up to which the edge is valid.
    Wanted,
    /// `last_valid` is ignored.
    NotWanted,
}

type MotionFn = dyn Fn(&[f64], &[f64], LastValid) -> MotionCheck + Send + Sync;
type GoalFn = dyn Fn(&[f64]) -> f64 + Send + Sync;

/// A closure the shim calls back, with its panic slot and a call counter.
struct Callback<F: ?Sized> {
    panic: Mutex<Option<String>>,
    calls: AtomicU64,
    f: Box<F>,
}

impl<F: ?Sized> Callback<F> {
    fn new(f: Box<F>) -> Box<Self> {
        Box::new(Callback {
            panic: Mutex::new(None),
            calls: AtomicU64::new(0),
            f,
        })
    }

    /// Runs `body` under `catch_unwind`; a panic is recorded and `None` returned.
    fn guarded<R>(&self, body: impl FnOnce(&F) -> R) -> Option<R> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        match panic::catch_unwind(AssertUnwindSafe(|| body(&self.f))) {
            Ok(r) => Some(r),
            Err(payload) => {
                let text = payload
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a panic with a non-string payload".to_owned());
                if let Ok(mut slot) = self.panic.lock() {
                    slot.get_or_insert(text);
                }
                None
            }
        }
    }

    fn take_panic(&self) -> Option<String> {
        self.panic.lock().ok().and_then(|mut s| s.take())
    }
}

/// Rebuilds a state slice from the shim's pointer.
///
/// # Safety
/// `q` must point to `n` readable `f64`s that stay valid for the returned lifetime.
unsafe fn state<'a>(q: *const f64, n: usize) -> &'a [f64] {
    if n == 0 || q.is_null() {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(q, n) }
    }
}

extern "C" fn state_trampoline(user: *mut c_void, q: *const f64, n: usize) -> c_int {
    // SAFETY: `user` is the `Callback<StateFn>` boxed in the `Problem` that registered this
    // trampoline; the box outlives the handle, and OMPL only calls during the handle's life.
    let cb = unsafe { &*(user as *const Callback<StateFn>) };
    // SAFETY: OMPL passes the `n` values of a state it owns for the duration of the call.
    let q = unsafe { state(q, n) };
    match cb.guarded(|f| f(q)) {
        Some(true) => 1,
        Some(false) => 0,
        None => -1,
    }
}

extern "C" fn motion_trampoline(
    user: *mut c_void,
    a: *const f64,
    b: *const f64,
    n: usize,
    last_valid: *mut f64,
) -> c_int {
    // SAFETY: as in `state_trampoline`, for the `Callback<MotionFn>` of the problem.
    let cb = unsafe { &*(user as *const Callback<MotionFn>) };
    // SAFETY: OMPL passes two states of `n` values valid for the call.
    let (a, b) = unsafe { (state(a, n), state(b, n)) };
    let wanted = if last_valid.is_null() {
        LastValid::NotWanted
    } else {
        LastValid::Wanted
    };
    match cb.guarded(|f| f(a, b, wanted)) {
        Some(MotionCheck::Valid) => 1,
        Some(MotionCheck::Invalid { last_valid: t }) => {
            if !last_valid.is_null() {
                // SAFETY: the shim passes either null or a valid, exclusive `double*`.
                unsafe {
                    *last_valid = if t.is_finite() {
                        t.clamp(0.0, 1.0)
                    } else {
                        0.0
                    }
                };
            }
            0
        }
        None => -1,
    }
}

extern "C" fn goal_trampoline(user: *mut c_void, q: *const f64, n: usize) -> f64 {
    // SAFETY: as in `state_trampoline`, for the `Callback<GoalFn>` of the problem.
    let cb = unsafe { &*(user as *const Callback<GoalFn>) };
    // SAFETY: OMPL passes a state of `n` values valid for the call.
    let q = unsafe { state(q, n) };
    cb.guarded(|f| f(q)).unwrap_or(f64::NAN)
}

// ---- the problem handle ------------------------------------------------------------------------

/// Solve options as the shim takes them.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SolveOptions {
    pub time_limit: f64,
    pub stop_at_exact_solution: bool,
    pub max_iterations: u32,
    pub convergence_window: u32,
    pub convergence_epsilon: f64,
    pub clear_before_solve: bool,
}

/// What the shim reports after a solve.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolveReport {
    pub planner_status: i32,
    pub aborted_by_callback: bool,
    pub distance_to_goal: f64,
    pub planning_time: f64,
    pub path_states: usize,
}

/// An OMPL problem (space, space information, problem definition, planner) and the Rust
/// callbacks it calls.
pub(crate) struct Problem {
    handle: NonNull<sys::ompl_shim_problem>,
    dim: usize,
    // Callbacks are boxed so their addresses stay fixed; they are dropped after the handle.
    validity: Option<Box<Callback<StateFn>>>,
    motion: Option<Box<Callback<MotionFn>>>,
    goal: Option<Box<Callback<GoalFn>>>,
}

// SAFETY: the handle is only touched through `&mut self` (or `&self` for read-only queries that
// the shim does not synchronise with writers, which `&self`/`&mut self` exclusivity already
// prevents), and OMPL's objects have no thread affinity. The callbacks are `Send + Sync`.
// `Problem` is deliberately not `Sync`: two threads must not drive one OMPL planner at once.
unsafe impl Send for Problem {}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("dim", &self.dim)
            .finish_non_exhaustive()
    }
}

impl Drop for Problem {
    fn drop(&mut self) {
        // SAFETY: the handle came from `ompl_shim_problem_new` and is freed exactly once, here,
        // before the callbacks it points to are dropped (fields drop after `drop` returns).
        unsafe { sys::ompl_shim_problem_free(self.handle.as_ptr()) };
    }
}

impl Problem {
    /// A problem over a `RealVectorStateSpace` with the given bounds, seeded with `seed`.
    pub fn new(lower: &[f64], upper: &[f64], seed: u64) -> ShimResult<Self> {
        install_log_handler();
        if lower.len() != upper.len() {
            return Err(ShimFailure {
                status: ShimStatus::BadArgument,
                message: "lower and upper bounds differ in length".into(),
            });
        }
        let mut raw = std::ptr::null_mut();
        // SAFETY: the bound slices hold `lower.len()` values each; `raw` is a valid out-pointer.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_new(
                lower.len(),
                lower.as_ptr(),
                upper.as_ptr(),
                seed,
                &mut raw,
                m,
                l,
            )
        })?;
        Self::adopt(raw, lower.len())
    }

    /// Owns the problem the shim created at `raw` (a null pointer is an error).
    fn adopt(raw: *mut sys::ompl_shim_problem, dim: usize) -> ShimResult<Self> {
        let handle = NonNull::new(raw).ok_or_else(|| ShimFailure {
            status: ShimStatus::Exception,
            message: "the shim returned a null problem".into(),
        })?;
        Ok(Problem {
            handle,
            dim,
            validity: None,
            motion: None,
            goal: None,
        })
    }

    /// A problem over OMPL's `CompoundStateSpace` of one `RealVectorStateSpace` per part
    /// (`parts[i]` dimensions each), the bounds of all parts flat; every state is flat too.
    pub fn new_compound(
        parts: &[usize],
        lower: &[f64],
        upper: &[f64],
        seed: u64,
    ) -> ShimResult<Self> {
        install_log_handler();
        let dim: usize = parts.iter().sum();
        if lower.len() != dim || upper.len() != dim {
            return Err(ShimFailure {
                status: ShimStatus::BadArgument,
                message: format!(
                    "the parts have {dim} dimensions but the bounds {} lower and {} upper values",
                    lower.len(),
                    upper.len()
                ),
            });
        }
        let mut raw = std::ptr::null_mut();
        // SAFETY: `parts` holds `parts.len()` sizes and the bound slices their sum of values
        // each (checked above); `raw` is a valid out-pointer.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_new_compound(
                parts.len(),
                parts.as_ptr(),
                lower.as_ptr(),
                upper.as_ptr(),
                seed,
                &mut raw,
                m,
                l,
            )
        })?;
        Self::adopt(raw, dim)
    }

    /// The space's own distance between two states (OMPL's `StateSpace::distance`).
    pub fn distance(&self, a: &[f64], b: &[f64]) -> ShimResult<f64> {
        if a.len() != b.len() {
            return Err(ShimFailure {
                status: ShimStatus::BadArgument,
                message: format!("states of {} and {} values", a.len(), b.len()),
            });
        }
        let mut d = f64::NAN;
        // SAFETY: `a` and `b` hold `a.len()` values each (the shim checks it against the
        // space); `d` is a valid out-pointer.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_distance(
                self.ptr(),
                a.as_ptr(),
                b.as_ptr(),
                a.len(),
                &mut d,
                m,
                l,
            )
        })?;
        Ok(d)
    }

    fn ptr(&self) -> *mut sys::ompl_shim_problem {
        self.handle.as_ptr()
    }

    pub fn set_state_validity(&mut self, f: Box<StateFn>) -> ShimResult<()> {
        let cb = Callback::new(f);
        let user = &*cb as *const Callback<StateFn> as *mut c_void;
        // SAFETY: `user` points into a box we keep in `self` for as long as the handle lives.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_set_state_validity(
                self.ptr(),
                Some(state_trampoline),
                user,
                m,
                l,
            )
        })?;
        self.validity = Some(cb);
        Ok(())
    }

    pub fn set_motion_validity(&mut self, f: Option<Box<MotionFn>>) -> ShimResult<()> {
        match f {
            Some(f) => {
                let cb = Callback::new(f);
                let user = &*cb as *const Callback<MotionFn> as *mut c_void;
                // SAFETY: as in `set_state_validity`.
                call(|m, l| unsafe {
                    sys::ompl_shim_problem_set_motion_validity(
                        self.ptr(),
                        Some(motion_trampoline),
                        user,
                        m,
                        l,
                    )
                })?;
                self.motion = Some(cb);
            }
            None => {
                // SAFETY: a null callback restores OMPL's discrete validator; the old closure is
                // dropped only after the shim no longer references it.
                call(|m, l| unsafe {
                    sys::ompl_shim_problem_set_motion_validity(
                        self.ptr(),
                        None,
                        std::ptr::null_mut(),
                        m,
                        l,
                    )
                })?;
                self.motion = None;
            }
        }
        Ok(())
    }

    pub fn set_resolution(&mut self, fraction: f64) -> ShimResult<()> {
        // SAFETY: plain value argument on a live handle.
        call(|m, l| unsafe { sys::ompl_shim_problem_set_resolution(self.ptr(), fraction, m, l) })
    }

    pub fn set_start(&mut self, q: &[f64]) -> ShimResult<()> {
        // SAFETY: `q` holds `q.len()` values; the shim checks the dimension.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_set_start(self.ptr(), q.as_ptr(), q.len(), m, l)
        })
    }

    pub fn set_goal_states(
        &mut self,
        flat: &[f64],
        count: usize,
        threshold: f64,
    ) -> ShimResult<()> {
        debug_assert_eq!(flat.len(), count * self.dim);
        // SAFETY: `flat` holds `count * dim` values (checked by the caller and the assert).
        call(|m, l| unsafe {
            sys::ompl_shim_problem_set_goal_states(
                self.ptr(),
                flat.as_ptr(),
                count,
                self.dim,
                threshold,
                m,
                l,
            )
        })?;
        self.goal = None;
        Ok(())
    }

    pub fn set_goal_region(&mut self, f: Box<GoalFn>, threshold: f64) -> ShimResult<()> {
        let cb = Callback::new(f);
        let user = &*cb as *const Callback<GoalFn> as *mut c_void;
        // SAFETY: as in `set_state_validity`.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_set_goal_region(
                self.ptr(),
                Some(goal_trampoline),
                user,
                threshold,
                m,
                l,
            )
        })?;
        self.goal = Some(cb);
        Ok(())
    }

    pub fn set_path_length_objective(&mut self, cost_threshold: Option<f64>) -> ShimResult<()> {
        let t = cost_threshold.unwrap_or(f64::NAN);
        // SAFETY: plain value argument on a live handle.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_set_path_length_objective(self.ptr(), t, m, l)
        })
    }

    pub fn set_planner(&mut self, name: &str) -> ShimResult<()> {
        let name = cstring(name)?;
        // SAFETY: `name` is NUL-terminated and lives across the call.
        call(|m, l| unsafe { sys::ompl_shim_problem_set_planner(self.ptr(), name.as_ptr(), m, l) })
    }

    /// The planner's parameters as (name, value, range suggestion), in OMPL's order.
    pub fn params(&self) -> ShimResult<Vec<(String, String, String)>> {
        let text = self.read_string(|buf, len, needed, m, l| {
            // SAFETY: `buf` has `len` writable bytes; `needed` is a valid out-pointer.
            unsafe { sys::ompl_shim_problem_params(self.ptr(), buf, len, needed, m, l) }
        })?;
        Ok(text
            .split('\u{1e}')
            .filter(|r| !r.is_empty())
            .map(|r| {
                let mut f = r.split('\u{1f}');
                let mut next = || f.next().unwrap_or_default().to_owned();
                (next(), next(), next())
            })
            .collect())
    }

    pub fn set_param(&mut self, key: &str, value: &str) -> ShimResult<()> {
        let (key, value) = (cstring(key)?, cstring(value)?);
        // SAFETY: both strings are NUL-terminated and live across the call.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_set_param(self.ptr(), key.as_ptr(), value.as_ptr(), m, l)
        })
    }

    pub fn param(&self, key: &str) -> ShimResult<String> {
        let key = cstring(key)?;
        self.read_string(|buf, len, needed, m, l| {
            // SAFETY: as in `params`; `key` is NUL-terminated.
            unsafe {
                sys::ompl_shim_problem_get_param(self.ptr(), key.as_ptr(), buf, len, needed, m, l)
            }
        })
    }

    /// Calls a shim function that fills a caller buffer, growing it once if too small.
    fn read_string(
        &self,
        f: impl Fn(*mut c_char, usize, *mut usize, *mut c_char, usize) -> c_int,
    ) -> ShimResult<String> {
        let mut buf = vec![0 as c_char; 4096];
        let mut needed = 0usize;
        let first = call(|m, l| f(buf.as_mut_ptr(), buf.len(), &mut needed, m, l));
        match first {
            Err(ShimFailure {
                status: ShimStatus::BufferTooSmall,
                ..
            }) => {
                buf = vec![0 as c_char; needed];
                call(|m, l| f(buf.as_mut_ptr(), buf.len(), &mut needed, m, l))?;
            }
            other => other?,
        }
        // SAFETY: on success the shim wrote a NUL-terminated string into `buf`.
        Ok(unsafe { CStr::from_ptr(buf.as_ptr()) }
            .to_string_lossy()
            .into_owned())
    }

    /// Solves; a panic in any callback becomes `Err(CallbackPanic)` via [`Problem::take_panic`].
    pub fn solve(&mut self, o: &SolveOptions) -> ShimResult<SolveReport> {
        let options = sys::ompl_shim_solve_options {
            time_limit: o.time_limit,
            stop_at_exact_solution: c_int::from(o.stop_at_exact_solution),
            max_iterations: o.max_iterations,
            convergence_window: o.convergence_window,
            convergence_epsilon: o.convergence_epsilon,
            clear_before_solve: c_int::from(o.clear_before_solve),
        };
        let mut r = sys::ompl_shim_solve_result::default();
        // SAFETY: options and result are valid for the call; callbacks are owned by `self`.
        call(|m, l| unsafe { sys::ompl_shim_problem_solve(self.ptr(), &options, &mut r, m, l) })?;
        Ok(SolveReport {
            planner_status: r.planner_status,
            aborted_by_callback: r.aborted_by_callback != 0,
            distance_to_goal: r.distance_to_goal,
            planning_time: r.planning_time,
            path_states: r.path_states,
        })
    }

    /// The first panic recorded by any callback since the last call, as (callback, message).
    pub fn take_panic(&self) -> Option<(&'static str, String)> {
        let take = |c: Option<&Box<Callback<StateFn>>>| c.and_then(|c| c.take_panic());
        let v = take(self.validity.as_ref()).map(|m| ("state validity", m));
        let mo = self
            .motion
            .as_ref()
            .and_then(|c| c.take_panic())
            .map(|m| ("motion validity", m));
        let g = self
            .goal
            .as_ref()
            .and_then(|c| c.take_panic())
            .map(|m| ("goal distance", m));
        v.or(mo).or(g)
    }

    /// Calls made to the state and motion validity callbacks so far.
    pub fn callback_calls(&self) -> (u64, u64) {
        let count = |c: Option<u64>| c.unwrap_or(0);
        (
            count(
                self.validity
                    .as_ref()
                    .map(|c| c.calls.load(Ordering::Relaxed)),
            ),
            count(
                self.motion
                    .as_ref()
                    .map(|c| c.calls.load(Ordering::Relaxed)),
            ),
        )
    }

    pub fn simplify(&mut self, max_time: f64) -> ShimResult<usize> {
        let mut n = 0usize;
        // SAFETY: `n` is a valid out-pointer.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_simplify(self.ptr(), max_time, &mut n, m, l)
        })?;
        Ok(n)
    }

    pub fn interpolate(&mut self, count: usize) -> ShimResult<usize> {
        let mut n = 0usize;
        // SAFETY: `n` is a valid out-pointer.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_interpolate(self.ptr(), count, &mut n, m, l)
        })?;
        Ok(n)
    }

    /// The stored solution path, row-major (`states x dim`).
    pub fn path(&self, states: usize) -> ShimResult<Vec<f64>> {
        let mut out = vec![0.0; states * self.dim];
        let mut n = 0usize;
        // SAFETY: `out` has room for `states * dim` values, which the shim checks.
        call(|m, l| unsafe {
            sys::ompl_shim_problem_path(self.ptr(), out.as_mut_ptr(), out.len(), &mut n, m, l)
        })?;
        out.truncate(n * self.dim);
        Ok(out)
    }
}

impl From<ShimFailure> for crate::error::MotionError {
    fn from(f: ShimFailure) -> Self {
        crate::error::MotionError::Ffi {
            status: f.status,
            message: f.message,
        }
    }
}
