//! The raw C ABI of the shim, without the safe wrapper in `motion`: status codes, message
//! buffers, null handling, the exception barrier (every kind of throw, and real throws from
//! inside libompl) and the strict planner/parameter checks.
#![allow(unsafe_code)]

use std::ffi::{CStr, c_char, c_int, c_void};
use std::ptr::{self, NonNull};

use ompl_sys::*;

const MSG_LEN: usize = 256;

fn text(buf: &[c_char]) -> String {
    // SAFETY: every test buffer is NUL-terminated by the shim (or zero-initialised).
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

/// Silences OMPL's console output (it prints to stdout by default).
fn quiet() {
    // SAFETY: a null handler is allowed (silence); no message buffer.
    let status = unsafe { ompl_shim_set_log_handler(None, OMPL_SHIM_LOG_NONE, ptr::null_mut(), 0) };
    assert_eq!(status, OMPL_SHIM_OK);
}

/// A 2-D problem over [-1, 1]^2, freed on drop.
struct Problem(NonNull<ompl_shim_problem>);

impl Problem {
    fn new() -> Problem {
        quiet();
        let (lower, upper) = ([-1.0, -1.0], [1.0, 1.0]);
        let mut out = ptr::null_mut();
        let mut msg = [0 as c_char; MSG_LEN];
        // SAFETY: two bounds of two values each, a valid out-pointer and message buffer.
        let status = unsafe {
            ompl_shim_problem_new(
                2,
                lower.as_ptr(),
                upper.as_ptr(),
                7,
                &mut out,
                msg.as_mut_ptr(),
                MSG_LEN,
            )
        };
        assert_eq!(status, OMPL_SHIM_OK, "{}", text(&msg));
        Problem(NonNull::new(out).expect("a handle on success"))
    }

    fn ptr(&self) -> *mut ompl_shim_problem {
        self.0.as_ptr()
    }

    fn set_planner(&self, name: &CStr, msg: &mut [c_char]) -> ompl_shim_status {
        // SAFETY: a live handle, a NUL-terminated name and a buffer of msg.len() bytes.
        unsafe {
            ompl_shim_problem_set_planner(self.ptr(), name.as_ptr(), msg.as_mut_ptr(), msg.len())
        }
    }

    fn set_param(&self, key: &CStr, value: &CStr, msg: &mut [c_char]) -> ompl_shim_status {
        // SAFETY: a live handle, NUL-terminated key and value, a buffer of msg.len() bytes.
        unsafe {
            ompl_shim_problem_set_param(
                self.ptr(),
                key.as_ptr(),
                value.as_ptr(),
                msg.as_mut_ptr(),
                msg.len(),
            )
        }
    }

    fn get_param(&self, key: &CStr) -> (ompl_shim_status, String) {
        let mut buf = [0 as c_char; MSG_LEN];
        let mut needed = 0;
        let mut msg = [0 as c_char; MSG_LEN];
        // SAFETY: a live handle, a NUL-terminated key, two buffers of MSG_LEN bytes.
        let status = unsafe {
            ompl_shim_problem_get_param(
                self.ptr(),
                key.as_ptr(),
                buf.as_mut_ptr(),
                MSG_LEN,
                &mut needed,
                msg.as_mut_ptr(),
                MSG_LEN,
            )
        };
        (
            status,
            if status == OMPL_SHIM_OK {
                text(&buf)
            } else {
                text(&msg)
            },
        )
    }
}

impl Drop for Problem {
    fn drop(&mut self) {
        // SAFETY: the handle came from ompl_shim_problem_new and is freed once.
        unsafe { ompl_shim_problem_free(self.ptr()) };
    }
}

#[test]
fn version_is_1_5() {
    let (mut major, mut minor, mut patch) = (0, 0, 0);
    // SAFETY: valid out-pointers.
    unsafe { ompl_shim_version(&mut major, &mut minor, &mut patch) };
    assert_eq!((major, minor), (1, 5));
    assert!(patch >= 0);
}

#[test]
fn every_kind_of_throw_is_caught() {
    let cases = [
        (
            OMPL_SHIM_THROW_OMPL,
            OMPL_SHIM_EXCEPTION,
            "OMPL exception: selftest: ompl::Exception",
        ),
        (
            OMPL_SHIM_THROW_STD,
            OMPL_SHIM_EXCEPTION,
            "C++ exception: selftest: std::runtime_error",
        ),
        (
            OMPL_SHIM_THROW_OTHER,
            OMPL_SHIM_UNKNOWN_EXCEPTION,
            "unknown C++ exception",
        ),
        (-7, OMPL_SHIM_BAD_ARGUMENT, "unknown selftest kind -7"),
    ];
    for (kind, expected, message) in cases {
        let mut msg = [0 as c_char; MSG_LEN];
        // SAFETY: a message buffer of MSG_LEN bytes.
        let status = unsafe { ompl_shim_selftest_throw(kind, msg.as_mut_ptr(), MSG_LEN) };
        assert_eq!(status, expected, "kind {kind}: {}", text(&msg));
        assert_eq!(text(&msg), message, "kind {kind}");
    }
}

#[test]
fn messages_are_truncated_to_the_buffer() {
    let mut one = [b'x' as c_char; 1];
    // SAFETY: a 1-byte buffer: room for the terminating NUL only.
    let status = unsafe { ompl_shim_selftest_throw(OMPL_SHIM_THROW_STD, one.as_mut_ptr(), 1) };
    assert_eq!(status, OMPL_SHIM_EXCEPTION);
    assert_eq!(one[0], 0);
    let mut small = [b'x' as c_char; 8];
    // SAFETY: the buffer holds 8 bytes and 7 are declared: the shim writes 6 characters and the
    // NUL; the guard byte beyond the declared length must stay untouched.
    let status = unsafe { ompl_shim_selftest_throw(OMPL_SHIM_THROW_STD, small.as_mut_ptr(), 7) };
    assert_eq!(status, OMPL_SHIM_EXCEPTION);
    assert_eq!(text(&small), "C++ ex");
    assert_eq!(small[7], b'x' as c_char);
    // SAFETY: a null buffer with length 0: nothing is written, the status still comes back.
    let status = unsafe { ompl_shim_selftest_throw(OMPL_SHIM_THROW_OTHER, ptr::null_mut(), 0) };
    assert_eq!(status, OMPL_SHIM_UNKNOWN_EXCEPTION);
}

#[test]
fn null_handles_and_bad_bounds_are_bad_arguments() {
    let mut msg = [0 as c_char; MSG_LEN];
    // SAFETY: a null problem is rejected before use.
    let status = unsafe {
        ompl_shim_problem_set_planner(
            ptr::null_mut(),
            c"RRTConnect".as_ptr(),
            msg.as_mut_ptr(),
            MSG_LEN,
        )
    };
    assert_eq!(status, OMPL_SHIM_BAD_ARGUMENT);
    assert_eq!(text(&msg), "null problem handle");
    let (lower, upper) = ([0.0, 1.0], [1.0, 1.0]);
    let mut out = ptr::null_mut();
    // SAFETY: two bounds of two values each (the second dimension is empty: lower == upper).
    let status = unsafe {
        ompl_shim_problem_new(
            2,
            lower.as_ptr(),
            upper.as_ptr(),
            0,
            &mut out,
            msg.as_mut_ptr(),
            MSG_LEN,
        )
    };
    assert_eq!(status, OMPL_SHIM_BAD_ARGUMENT, "{}", text(&msg));
    assert!(text(&msg).contains("dimension 1"), "{}", text(&msg));
    assert!(out.is_null());
    // SAFETY: freeing NULL is a no-op.
    unsafe { ompl_shim_problem_free(ptr::null_mut()) };
}

#[test]
fn every_listed_planner_can_be_constructed_and_no_unsupported_one() {
    // SAFETY: no arguments.
    let n = unsafe { ompl_shim_planner_count() };
    let names: Vec<&CStr> = (0..n)
        .map(|i| {
            // SAFETY: i < count: a NUL-terminated string of static storage duration.
            let p = unsafe { ompl_shim_planner_name(i) };
            assert!(!p.is_null(), "planner {i}");
            // SAFETY: as above.
            unsafe { CStr::from_ptr(p) }
        })
        .collect();
    // SAFETY: an index past the end is answered with NULL.
    assert!(unsafe { ompl_shim_planner_name(n) }.is_null());
    for expected in [
        c"RRTstar",
        c"RRTConnect",
        c"PRMstar",
        c"BITstar",
        c"LazyPRM",
        c"KPIECE1",
    ] {
        assert!(names.contains(&expected), "{expected:?} missing");
    }
    let p = Problem::new();
    let mut msg = [0 as c_char; MSG_LEN];
    for name in &names {
        assert_eq!(
            p.set_planner(name, &mut msg),
            OMPL_SHIM_OK,
            "{name:?}: {}",
            text(&msg)
        );
    }
    // SAFETY: no arguments.
    let unsupported = unsafe { ompl_shim_unsupported_planner_count() };
    assert!(unsupported > 0);
    for i in 0..unsupported {
        // SAFETY: i < count: static NUL-terminated strings.
        let (name, reason) = unsafe {
            (
                CStr::from_ptr(ompl_shim_unsupported_planner_name(i)),
                CStr::from_ptr(ompl_shim_unsupported_planner_reason(i)),
            )
        };
        assert!(!names.contains(&name), "{name:?} is listed as both");
        assert!(!reason.is_empty());
        assert_eq!(
            p.set_planner(name, &mut msg),
            OMPL_SHIM_UNKNOWN_PLANNER,
            "{name:?}"
        );
    }
}

#[test]
fn an_unknown_planner_name_is_its_own_status() {
    let p = Problem::new();
    let mut msg = [0 as c_char; MSG_LEN];
    assert_eq!(
        p.set_planner(c"RRTFast", &mut msg),
        OMPL_SHIM_UNKNOWN_PLANNER
    );
    assert_eq!(text(&msg), "unknown planner 'RRTFast'");
    // Parameters need a planner first.
    assert_eq!(p.set_param(c"range", c"0.5", &mut msg), OMPL_SHIM_NOT_READY);
    assert_eq!(p.set_planner(c"RRTConnect", &mut msg), OMPL_SHIM_OK);
    assert_eq!(text(&msg), "");
}

#[test]
fn unknown_keys_and_bad_values_are_told_apart() {
    let p = Problem::new();
    let mut msg = [0 as c_char; MSG_LEN];
    assert_eq!(p.set_planner(c"RRTConnect", &mut msg), OMPL_SHIM_OK);
    assert_eq!(
        p.set_param(c"no_such_param", c"1", &mut msg),
        OMPL_SHIM_UNKNOWN_PARAM
    );
    assert_eq!(
        text(&msg),
        "planner RRTConnect has no parameter 'no_such_param'"
    );
    for bad in [c"fast", c"", c"0.5x", c"nan"] {
        assert_eq!(
            p.set_param(c"range", bad, &mut msg),
            OMPL_SHIM_BAD_PARAM_VALUE,
            "{bad:?}"
        );
        assert!(text(&msg).contains("cannot parse"), "{}", text(&msg));
    }
    assert_eq!(
        p.set_param(c"intermediate_states", c"maybe", &mut msg),
        OMPL_SHIM_BAD_PARAM_VALUE
    );
    // A good value round-trips through getParam.
    assert_eq!(
        p.set_param(c"range", c"0.25", &mut msg),
        OMPL_SHIM_OK,
        "{}",
        text(&msg)
    );
    assert_eq!(p.get_param(c"range"), (OMPL_SHIM_OK, "0.25".to_owned()));
    let (status, message) = p.get_param(c"no_such_param");
    assert_eq!(status, OMPL_SHIM_UNKNOWN_PARAM, "{message}");
}

#[test]
fn a_throw_inside_libompl_is_caught() {
    let p = Problem::new();
    let mut msg = [0 as c_char; MSG_LEN];
    // StateSpace::setLongestValidSegmentFraction (in libompl.so) throws ompl::Exception for a
    // fraction outside (0, 1): the exception crosses from the library into the shim's guard.
    // SAFETY: a live handle and a buffer of MSG_LEN bytes.
    let status =
        unsafe { ompl_shim_problem_set_resolution(p.ptr(), 2.0, msg.as_mut_ptr(), MSG_LEN) };
    assert_eq!(status, OMPL_SHIM_EXCEPTION, "{}", text(&msg));
    assert!(text(&msg).starts_with("OMPL exception: "), "{}", text(&msg));
}

extern "C" fn refuse(_user: *mut c_void, _q: *const f64, _dim: usize) -> c_int {
    -1
}

#[test]
fn a_callback_that_fails_aborts_the_solve() {
    let p = Problem::new();
    let mut msg = [0 as c_char; MSG_LEN];
    let options = ompl_shim_solve_options {
        time_limit: 5.0,
        max_iterations: 1000,
        ..Default::default()
    };
    let mut result = ompl_shim_solve_result::default();
    // SAFETY: a live handle, valid options/result pointers, a buffer of MSG_LEN bytes.
    let status = unsafe {
        ompl_shim_problem_solve(p.ptr(), &options, &mut result, msg.as_mut_ptr(), MSG_LEN)
    };
    assert_eq!(status, OMPL_SHIM_NOT_READY, "{}", text(&msg));
    assert_eq!(p.set_planner(c"RRTConnect", &mut msg), OMPL_SHIM_OK);
    let (start, goal) = ([-0.5, -0.5], [0.5, 0.5]);
    // SAFETY: a live handle; `refuse` is a valid callback for the whole test and ignores `user`;
    // start and goal hold 2 values each.
    unsafe {
        assert_eq!(
            ompl_shim_problem_set_state_validity(
                p.ptr(),
                Some(refuse),
                ptr::null_mut(),
                msg.as_mut_ptr(),
                MSG_LEN
            ),
            OMPL_SHIM_OK
        );
        assert_eq!(
            ompl_shim_problem_set_start(p.ptr(), start.as_ptr(), 2, msg.as_mut_ptr(), MSG_LEN),
            OMPL_SHIM_OK
        );
        assert_eq!(
            ompl_shim_problem_set_goal_states(
                p.ptr(),
                goal.as_ptr(),
                1,
                2,
                0.0,
                msg.as_mut_ptr(),
                MSG_LEN
            ),
            OMPL_SHIM_OK
        );
    }
    // SAFETY: as for the first solve.
    let status = unsafe {
        ompl_shim_problem_solve(p.ptr(), &options, &mut result, msg.as_mut_ptr(), MSG_LEN)
    };
    assert_eq!(status, OMPL_SHIM_OK, "{}", text(&msg));
    assert_eq!(result.aborted_by_callback, 1);
    assert_ne!(
        result.planner_status,
        OMPL_SHIM_PLANNER_EXACT_SOLUTION as c_int
    );
    assert_eq!(result.path_states, 0);
}

/// What the worker-thread test's callback records.
struct ThreadProbe {
    main: std::thread::ThreadId,
    calls_off_main: std::sync::atomic::AtomicUsize,
}

/// Valid for x <= 0.9, abort (-1) beyond; counts the calls made off the test's thread. Like
/// motion's trampolines it never unwinds: a panic would become -1.
extern "C" fn abort_far_right(user: *mut c_void, q: *const f64, dim: usize) -> c_int {
    std::panic::catch_unwind(|| {
        // SAFETY: `user` is the test's `ThreadProbe`, alive for the whole solve.
        let probe = unsafe { &*(user as *const ThreadProbe) };
        if std::thread::current().id() != probe.main {
            probe
                .calls_off_main
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        // SAFETY: the shim passes `dim` values valid for the call.
        let q = unsafe { std::slice::from_raw_parts(q, dim) };
        if q[0] > 0.9 { -1 } else { 1 }
    })
    .unwrap_or(-1)
}

#[test]
fn a_callback_on_ompl_worker_threads_aborts_through_its_return_value() {
    // pRRT checks states on threads OMPL starts itself, out of reach of the shim's guard: the
    // only channel back is the callback's return value, and it is enough to stop the solve.
    let p = Problem::new();
    let mut msg = [0 as c_char; MSG_LEN];
    assert_eq!(
        p.set_planner(c"pRRT", &mut msg),
        OMPL_SHIM_OK,
        "{}",
        text(&msg)
    );
    let probe = ThreadProbe {
        main: std::thread::current().id(),
        calls_off_main: std::sync::atomic::AtomicUsize::new(0),
    };
    let user = &probe as *const ThreadProbe as *mut c_void;
    let (start, goal) = ([-0.5, -0.5], [0.5, 0.5]);
    // SAFETY: a live handle; the callback and `probe` outlive the solve; start and goal hold
    // 2 values each.
    unsafe {
        assert_eq!(
            ompl_shim_problem_set_state_validity(
                p.ptr(),
                Some(abort_far_right),
                user,
                msg.as_mut_ptr(),
                MSG_LEN
            ),
            OMPL_SHIM_OK
        );
        assert_eq!(
            ompl_shim_problem_set_start(p.ptr(), start.as_ptr(), 2, msg.as_mut_ptr(), MSG_LEN),
            OMPL_SHIM_OK
        );
        assert_eq!(
            ompl_shim_problem_set_goal_states(
                p.ptr(),
                goal.as_ptr(),
                1,
                2,
                0.0,
                msg.as_mut_ptr(),
                MSG_LEN
            ),
            OMPL_SHIM_OK
        );
    }
    let options = ompl_shim_solve_options {
        time_limit: 30.0,
        ..Default::default()
    };
    let mut result = ompl_shim_solve_result::default();
    // SAFETY: a live handle, valid options/result pointers, a buffer of MSG_LEN bytes.
    let status = unsafe {
        ompl_shim_problem_solve(p.ptr(), &options, &mut result, msg.as_mut_ptr(), MSG_LEN)
    };
    assert_eq!(status, OMPL_SHIM_OK, "{}", text(&msg));
    assert_eq!(result.aborted_by_callback, 1);
    assert!(
        result.planning_time < 30.0,
        "the abort did not stop the solve"
    );
    assert!(
        probe
            .calls_off_main
            .load(std::sync::atomic::Ordering::Relaxed)
            > 0,
        "pRRT checked no state on a thread of its own"
    );
}
