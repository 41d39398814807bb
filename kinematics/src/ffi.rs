//! The one module of `kinematics` that calls into C++ (through `kdl-sys`).
//!
//! [`ChainHandle`] owns a `kdl_shim_chain` (a `KDL::Chain` plus its FK, Jacobian and IK solvers).
//! Its methods check only what memory safety needs; joint counts and segment numbers are passed
//! to KDL unchanged so that KDL's own checks (and the shim's guards) are exercised by the barrier
//! tests below. The safe [`crate::Chain`] validates its inputs before calling in here.
#![allow(unsafe_code)]

use std::ffi::{CString, c_char, c_int};
use std::ptr::{self, NonNull};

use kdl_sys as sys;

use crate::error::{KinematicsError, SolverCode};
use crate::ik_options::IkSolverKind;

/// Size of the message buffer handed to every shim call.
const MSG_LEN: usize = 512;

/// A message buffer for one shim call.
struct Msg([c_char; MSG_LEN]);

impl Msg {
    fn new() -> Self {
        Self([0; MSG_LEN])
    }

    fn ptr(&mut self) -> *mut c_char {
        self.0.as_mut_ptr()
    }

    fn text(&self) -> String {
        c_text(&self.0)
    }
}

/// The text of a C string buffer up to its first NUL (or its end, should there be none).
fn c_text(buf: &[c_char]) -> String {
    let bytes: Vec<u8> = buf
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Turns a shim status into a `Result`: negative codes are KDL solver errors, positive ones the
/// shim's own (bad argument, exception).
fn check(status: c_int, msg: &Msg, solver: Option<IkSolverKind>) -> Result<(), KinematicsError> {
    match status {
        sys::KDL_SHIM_OK => Ok(()),
        code if code < 0 => Err(KinematicsError::Solver {
            code: SolverCode::from_raw(code, solver),
            message: msg.text(),
        }),
        code => Err(KinematicsError::Ffi {
            status: code,
            message: msg.text(),
        }),
    }
}

/// The joint type of a segment as the shim encodes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ShimJoint {
    Fixed,
    Revolute,
    Prismatic,
}

/// One segment to hand to [`ChainHandle::new`], with owned C strings.
#[derive(Debug)]
pub(crate) struct SegmentDesc {
    pub segment_name: CString,
    pub joint_name: CString,
    pub joint: ShimJoint,
    pub origin: sys::kdl_shim_frame,
    pub axis: [f64; 3],
    pub lower: f64,
    pub upper: f64,
}

/// Owner of one `kdl_shim_chain`.
#[derive(Debug)]
pub(crate) struct ChainHandle(NonNull<sys::kdl_shim_chain>);

// SAFETY: the handle exclusively owns its heap object (the chain and the solvers that refer
// to it); nothing else holds a pointer to it, and neither KDL nor the shim keeps thread-local
// or thread-affine state, so the object may be used from, and freed on, another thread. It is
// not `Sync`: KDL's solvers and even `KDL::Joint::pose` (a `mutable` cache) write internal
// state, which is why every method that calls KDL takes `&mut self`.
unsafe impl Send for ChainHandle {}

impl Drop for ChainHandle {
    fn drop(&mut self) {
        // SAFETY: the pointer came from `kdl_shim_chain_new`, is owned by `self` alone and is
        // freed exactly once, here; `kdl_shim_chain_free` catches everything.
        unsafe { sys::kdl_shim_chain_free(self.0.as_ptr()) }
    }
}

/// The KDL version the shim was compiled against.
#[cfg(test)]
pub(crate) fn kdl_version() -> Result<(i32, i32, i32), KinematicsError> {
    let (mut major, mut minor, mut patch) = (0, 0, 0);
    let mut msg = Msg::new();
    // SAFETY: three valid out-pointers and a message buffer of MSG_LEN bytes.
    let status =
        unsafe { sys::kdl_shim_version(&mut major, &mut minor, &mut patch, msg.ptr(), MSG_LEN) };
    check(status, &msg, None)?;
    Ok((major, minor, patch))
}

/// KDL's default parameters of a position IK solver.
#[cfg(test)]
pub(crate) fn ik_params_default(
    kind: IkSolverKind,
) -> Result<sys::kdl_shim_ik_params, KinematicsError> {
    let mut params = sys::kdl_shim_ik_params::default();
    let mut msg = Msg::new();
    // SAFETY: a valid out-pointer and a message buffer of MSG_LEN bytes.
    let status = unsafe {
        sys::kdl_shim_ik_params_default(solver_id(kind), &mut params, msg.ptr(), MSG_LEN)
    };
    check(status, &msg, None)?;
    Ok(params)
}

fn solver_id(kind: IkSolverKind) -> c_int {
    match kind {
        IkSolverKind::Lma => sys::KDL_SHIM_IK_LMA,
        IkSolverKind::NrJl => sys::KDL_SHIM_IK_NR_JL,
    }
}

impl ChainHandle {
    /// Builds a KDL chain (and its solvers) from segment descriptions.
    pub(crate) fn new(segments: &[SegmentDesc]) -> Result<Self, KinematicsError> {
        let raw: Vec<sys::kdl_shim_segment_desc> = segments
            .iter()
            .map(|s| sys::kdl_shim_segment_desc {
                segment_name: s.segment_name.as_ptr(),
                joint_name: s.joint_name.as_ptr(),
                joint_type: match s.joint {
                    ShimJoint::Fixed => sys::KDL_SHIM_JOINT_FIXED,
                    ShimJoint::Revolute => sys::KDL_SHIM_JOINT_REVOLUTE,
                    ShimJoint::Prismatic => sys::KDL_SHIM_JOINT_PRISMATIC,
                },
                origin: s.origin,
                axis: s.axis,
                lower: s.lower,
                upper: s.upper,
            })
            .collect();
        let mut out: *mut sys::kdl_shim_chain = ptr::null_mut();
        let mut msg = Msg::new();
        // SAFETY: `raw` holds `raw.len()` descriptors whose name pointers borrow the CStrings of
        // `segments`, alive for the whole call; the shim copies the names; `out` is a valid
        // out-pointer; the message buffer holds MSG_LEN bytes.
        let status = unsafe {
            sys::kdl_shim_chain_new(raw.as_ptr(), raw.len(), &mut out, msg.ptr(), MSG_LEN)
        };
        check(status, &msg, None)?;
        NonNull::new(out)
            .map(Self)
            .ok_or_else(|| KinematicsError::Ffi {
                status,
                message: "kdl_shim_chain_new succeeded without a handle".into(),
            })
    }

    /// (number of joints, number of segments) as KDL counts them.
    pub(crate) fn counts(&self) -> Result<(usize, usize), KinematicsError> {
        let (mut joints, mut segments) = (0usize, 0usize);
        let mut msg = Msg::new();
        // SAFETY: a live handle, two valid out-pointers, a message buffer of MSG_LEN bytes. The
        // call only reads the chain.
        let status = unsafe {
            sys::kdl_shim_chain_counts(
                self.0.as_ptr(),
                &mut joints,
                &mut segments,
                msg.ptr(),
                MSG_LEN,
            )
        };
        check(status, &msg, None)?;
        Ok((joints, segments))
    }

    /// Name of segment `index` as stored in the KDL chain, truncated to `max_len` bytes.
    pub(crate) fn segment_name(
        &self,
        index: usize,
        max_len: usize,
    ) -> Result<String, KinematicsError> {
        let mut name = vec![0 as c_char; max_len.saturating_add(1)];
        let mut msg = Msg::new();
        // SAFETY: a live handle; `name` holds `name.len()` bytes and `msg` MSG_LEN; the shim
        // guards the index and NUL-terminates both buffers within their lengths.
        let status = unsafe {
            sys::kdl_shim_chain_segment_name(
                self.0.as_ptr(),
                index,
                name.as_mut_ptr(),
                name.len(),
                msg.ptr(),
                MSG_LEN,
            )
        };
        check(status, &msg, None)?;
        Ok(c_text(&name))
    }

    /// FK of the first `segment_nr` segments (negative: the whole chain).
    pub(crate) fn fk(
        &mut self,
        q: &[f64],
        segment_nr: i32,
    ) -> Result<sys::kdl_shim_frame, KinematicsError> {
        let mut out = sys::kdl_shim_frame::default();
        let mut msg = Msg::new();
        // SAFETY: a live handle used exclusively (`&mut self`); `q` is valid for `q.len()`
        // reads; `out` is a valid out-pointer; the message buffer holds MSG_LEN bytes.
        let status = unsafe {
            sys::kdl_shim_fk(
                self.0.as_ptr(),
                q.as_ptr(),
                q.len(),
                segment_nr,
                &mut out,
                msg.ptr(),
                MSG_LEN,
            )
        };
        check(status, &msg, None)?;
        Ok(out)
    }

    /// FK of every segment; `n_out` is the number of frames asked for.
    pub(crate) fn fk_all(
        &mut self,
        q: &[f64],
        n_out: usize,
    ) -> Result<Vec<sys::kdl_shim_frame>, KinematicsError> {
        let mut out = vec![sys::kdl_shim_frame::default(); n_out];
        let mut msg = Msg::new();
        // SAFETY: exclusive live handle; `q` valid for `q.len()` reads, `out` for `out.len()`
        // writes (the shim writes at most `n_out` frames); message buffer of MSG_LEN bytes.
        let status = unsafe {
            sys::kdl_shim_fk_all(
                self.0.as_ptr(),
                q.as_ptr(),
                q.len(),
                out.as_mut_ptr(),
                out.len(),
                msg.ptr(),
                MSG_LEN,
            )
        };
        check(status, &msg, None)?;
        Ok(out)
    }

    /// Column-major 6 x `columns` Jacobian.
    pub(crate) fn jacobian(
        &mut self,
        q: &[f64],
        columns: usize,
    ) -> Result<Vec<f64>, KinematicsError> {
        let len = columns.checked_mul(6).ok_or_else(|| KinematicsError::Ffi {
            status: sys::KDL_SHIM_BAD_ARGUMENT,
            message: "Jacobian size overflows".into(),
        })?;
        let mut out = vec![0.0; len];
        let mut msg = Msg::new();
        // SAFETY: exclusive live handle; `q` valid for `q.len()` reads, `out` for `out.len()`
        // writes (the shim checks the length before writing); message buffer of MSG_LEN bytes.
        let status = unsafe {
            sys::kdl_shim_jacobian(
                self.0.as_ptr(),
                q.as_ptr(),
                q.len(),
                out.as_mut_ptr(),
                out.len(),
                msg.ptr(),
                MSG_LEN,
            )
        };
        check(status, &msg, None)?;
        Ok(out)
    }

    /// Rebuilds one IK solver with new parameters.
    pub(crate) fn ik_configure(
        &mut self,
        kind: IkSolverKind,
        params: &sys::kdl_shim_ik_params,
    ) -> Result<(), KinematicsError> {
        let mut msg = Msg::new();
        // SAFETY: exclusive live handle (rebuilding a solver is a mutation); `params` is a valid
        // pointer for the call; message buffer of MSG_LEN bytes.
        let status = unsafe {
            sys::kdl_shim_ik_configure(self.0.as_ptr(), solver_id(kind), params, msg.ptr(), MSG_LEN)
        };
        check(status, &msg, None)
    }

    /// Position IK from `seed`; `n_out` joint values are asked for.
    pub(crate) fn ik(
        &mut self,
        kind: IkSolverKind,
        target: &sys::kdl_shim_frame,
        seed: &[f64],
        n_out: usize,
    ) -> Result<Vec<f64>, KinematicsError> {
        let mut out = vec![0.0; n_out];
        let mut msg = Msg::new();
        // SAFETY: exclusive live handle; `target` valid for reads; `seed` for `seed.len()` reads,
        // `out` for `out.len()` writes; message buffer of MSG_LEN bytes.
        let status = unsafe {
            sys::kdl_shim_ik(
                self.0.as_ptr(),
                solver_id(kind),
                target,
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
                msg.ptr(),
                MSG_LEN,
            )
        };
        check(status, &msg, Some(kind))?;
        Ok(out)
    }
}

/// Runs the shim's exception self-test: throws a C++ exception of `kind` inside the barrier.
#[cfg(test)]
fn selftest_throw(kind: c_int) -> Result<(), KinematicsError> {
    let mut msg = Msg::new();
    // SAFETY: the message buffer holds MSG_LEN bytes; the call touches nothing else.
    let status = unsafe { sys::kdl_shim_selftest_throw(kind, msg.ptr(), MSG_LEN) };
    check(status, &msg, None)
}

#[cfg(test)]
mod tests {
    //! Barrier tests: whatever KDL or the C++ runtime does on bad input comes back as a typed
    //! error, never as an abort or unwinding through `extern "C"`.
    use super::*;
    use crate::convert::{frame_from_isometry, ik_params};
    use crate::ik_options::IkOptions;
    use nalgebra::Isometry3;

    fn identity() -> sys::kdl_shim_frame {
        frame_from_isometry(&Isometry3::identity())
    }

    fn seg(name: &str, joint: ShimJoint, origin: sys::kdl_shim_frame) -> SegmentDesc {
        SegmentDesc {
            segment_name: CString::new(name).unwrap(),
            joint_name: CString::new(format!("{name}_joint")).unwrap(),
            joint,
            origin,
            axis: [0.0, 0.0, 1.0],
            lower: -1.0,
            upper: 1.0,
        }
    }

    /// Two revolute joints about z, links of 1 m along x, plus a fixed tool segment.
    fn two_link() -> ChainHandle {
        let mut along_x = identity();
        along_x.translation = [1.0, 0.0, 0.0];
        ChainHandle::new(&[
            seg("link1", ShimJoint::Revolute, identity()),
            seg("link2", ShimJoint::Revolute, along_x),
            seg("tool", ShimJoint::Fixed, along_x),
        ])
        .unwrap()
    }

    fn assert_solver(err: KinematicsError, expected: SolverCode) -> String {
        match err {
            KinematicsError::Solver { code, message } => {
                assert_eq!(code, expected, "{message}");
                message
            }
            other => panic!("expected a solver error {expected:?}, got {other:?}"),
        }
    }

    fn assert_ffi(err: KinematicsError, expected: c_int) -> String {
        match err {
            KinematicsError::Ffi { status, message } => {
                assert_eq!(status, expected, "{message}");
                message
            }
            other => panic!("expected shim status {expected}, got {other:?}"),
        }
    }

    #[test]
    fn ik_option_defaults_match_the_shims_kdl_defaults() {
        for kind in IkSolverKind::ALL {
            let shim = ik_params_default(kind).unwrap();
            let ours = ik_params(&IkOptions::kdl_default(kind));
            assert_eq!(shim.max_iterations, ours.max_iterations, "{kind:?}");
            assert_eq!(shim.eps, ours.eps, "{kind:?}");
            match kind {
                IkSolverKind::Lma => {
                    assert_eq!(shim.eps_joints, ours.eps_joints);
                    assert_eq!(shim.weights, ours.weights);
                }
                IkSolverKind::NrJl => {
                    assert_eq!(shim.vel_eps, ours.vel_eps);
                    assert_eq!(shim.vel_max_iterations, ours.vel_max_iterations);
                }
            }
        }
    }

    #[test]
    fn compiled_against_kdl_1_5() {
        let (major, minor, _) = kdl_version().unwrap();
        assert_eq!((major, minor), (1, 5));
    }

    #[test]
    fn counts_and_names_come_from_kdl() {
        let h = two_link();
        assert_eq!(h.counts().unwrap(), (2, 3));
        assert_eq!(h.segment_name(0, 64).unwrap(), "link1");
        assert_eq!(h.segment_name(2, 64).unwrap(), "tool");
        assert_eq!(h.segment_name(0, 3).unwrap(), "lin");
    }

    #[test]
    fn fk_through_kdl() {
        let mut h = two_link();
        let f = h.fk(&[0.0, 0.0], -1).unwrap();
        assert_eq!(f.translation, [2.0, 0.0, 0.0]);
        let f = h.fk(&[std::f64::consts::FRAC_PI_2, 0.0], 2).unwrap();
        assert!((f.translation[0]).abs() < 1e-12 && (f.translation[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fk_with_mismatched_joint_count_is_kdl_size_mismatch() {
        let mut h = two_link();
        let msg = assert_solver(h.fk(&[0.0; 3], -1).unwrap_err(), SolverCode::SizeMismatch);
        assert!(msg.contains("size"), "{msg}");
        assert_solver(h.fk(&[], -1).unwrap_err(), SolverCode::SizeMismatch);
        // KDL 1.5.1's all-segments FK reports a wrong joint count as -1 (E_NO_CONVERGE), not
        // E_SIZE_MISMATCH: still a typed solver error, passed through unchanged.
        assert!(
            matches!(
                h.fk_all(&[0.0], 3).unwrap_err(),
                KinematicsError::Solver {
                    code: SolverCode::NoConverge | SolverCode::SizeMismatch,
                    ..
                }
            ),
            "fk_all with 1 of 2 joint values"
        );
        assert_solver(
            h.jacobian(&[0.0; 5], 2).unwrap_err(),
            SolverCode::SizeMismatch,
        );
        // The handle is still usable afterwards.
        assert_eq!(h.fk(&[0.0, 0.0], -1).unwrap().translation, [2.0, 0.0, 0.0]);
    }

    #[test]
    fn ik_with_mismatched_sizes_is_kdl_size_mismatch() {
        let mut h = two_link();
        let target = h.fk(&[0.3, 0.2], -1).unwrap();
        for kind in [IkSolverKind::Lma, IkSolverKind::NrJl] {
            assert_solver(
                h.ik(kind, &target, &[0.0], 2).unwrap_err(),
                SolverCode::SizeMismatch,
            );
            assert_solver(
                h.ik(kind, &target, &[0.0, 0.0], 7).unwrap_err(),
                SolverCode::SizeMismatch,
            );
        }
    }

    #[test]
    fn segment_number_beyond_the_chain_is_kdl_out_of_range() {
        let mut h = two_link();
        assert_solver(h.fk(&[0.0, 0.0], 4).unwrap_err(), SolverCode::OutOfRange);
    }

    #[test]
    fn out_of_range_index_is_guarded_in_the_shim() {
        let h = two_link();
        let msg = assert_ffi(
            h.segment_name(3, 64).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        assert!(msg.contains("out of range"), "{msg}");
        assert_ffi(
            h.segment_name(usize::MAX, 64).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
    }

    #[test]
    fn wrong_output_sizes_are_guarded_in_the_shim() {
        let mut h = two_link();
        assert_ffi(
            h.fk_all(&[0.0, 0.0], 2).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        assert_ffi(
            h.fk_all(&[0.0, 0.0], 0).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        assert_ffi(
            h.jacobian(&[0.0, 0.0], 3).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
    }

    #[test]
    fn bad_segment_descriptions_are_rejected() {
        let mut zero_axis = seg("a", ShimJoint::Revolute, identity());
        zero_axis.axis = [0.0; 3];
        let msg = assert_ffi(
            ChainHandle::new(&[zero_axis]).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        assert!(msg.contains("a_joint") && msg.contains("axis"), "{msg}");

        let mut nan_origin = seg("b", ShimJoint::Prismatic, identity());
        nan_origin.origin.translation[1] = f64::NAN;
        assert_ffi(
            ChainHandle::new(&[nan_origin]).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );

        let mut inverted = seg("c", ShimJoint::Revolute, identity());
        inverted.lower = 1.0;
        inverted.upper = -1.0;
        assert_ffi(
            ChainHandle::new(&[inverted]).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
    }

    #[test]
    fn bad_ik_parameters_are_rejected_and_the_old_solver_kept() {
        let mut h = two_link();
        let mut p = ik_params_default(IkSolverKind::Lma).unwrap();
        p.eps = f64::NAN;
        assert_ffi(
            h.ik_configure(IkSolverKind::Lma, &p).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        p = ik_params_default(IkSolverKind::NrJl).unwrap();
        p.max_iterations = 0;
        assert_ffi(
            h.ik_configure(IkSolverKind::NrJl, &p).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        let target = h.fk(&[0.3, 0.2], -1).unwrap();
        h.ik(IkSolverKind::NrJl, &target, &[0.0, 0.0], 2).unwrap();
    }

    #[test]
    fn std_exception_is_caught() {
        let msg = assert_ffi(
            selftest_throw(sys::KDL_SHIM_THROW_STD).unwrap_err(),
            sys::KDL_SHIM_EXCEPTION,
        );
        assert!(msg.contains("std::runtime_error"), "{msg}");
    }

    #[test]
    fn kdl_error_is_caught() {
        let msg = assert_ffi(
            selftest_throw(sys::KDL_SHIM_THROW_KDL).unwrap_err(),
            sys::KDL_SHIM_EXCEPTION,
        );
        assert!(msg.contains("not feasible"), "{msg}");
    }

    #[test]
    fn kdl_joint_type_exception_is_caught() {
        let msg = assert_ffi(
            selftest_throw(sys::KDL_SHIM_THROW_KDL_JOINT).unwrap_err(),
            sys::KDL_SHIM_EXCEPTION,
        );
        assert!(msg.contains("Joint Type"), "{msg}");
    }

    #[test]
    fn out_of_range_exception_is_caught() {
        let msg = assert_ffi(
            selftest_throw(sys::KDL_SHIM_THROW_OUT_OF_RANGE).unwrap_err(),
            sys::KDL_SHIM_EXCEPTION,
        );
        assert!(msg.contains("C++ exception"), "{msg}");
    }

    #[test]
    fn non_exception_throw_is_caught() {
        let msg = assert_ffi(
            selftest_throw(sys::KDL_SHIM_THROW_OTHER).unwrap_err(),
            sys::KDL_SHIM_UNKNOWN_EXCEPTION,
        );
        assert!(msg.contains("unknown"), "{msg}");
        assert_ffi(selftest_throw(999).unwrap_err(), sys::KDL_SHIM_BAD_ARGUMENT);
    }

    #[test]
    fn long_messages_are_truncated_and_terminated() {
        // A 600-byte segment name in an error message is cut to the 512-byte buffer.
        let mut long = seg(&"x".repeat(600), ShimJoint::Revolute, identity());
        long.axis = [0.0; 3];
        let msg = assert_ffi(
            ChainHandle::new(&[long]).unwrap_err(),
            sys::KDL_SHIM_BAD_ARGUMENT,
        );
        assert_eq!(msg.len(), MSG_LEN - 1);
    }

    #[test]
    fn empty_chain_is_valid() {
        let mut h = ChainHandle::new(&[]).unwrap();
        assert_eq!(h.counts().unwrap(), (0, 0));
        assert_eq!(h.fk(&[], -1).unwrap().translation, [0.0; 3]);
        assert!(h.fk_all(&[], 0).unwrap().is_empty());
    }
}
