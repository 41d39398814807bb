//! Raw bindings to Relay's extern "C" shim over the system OMPL (`shim/ompl_shim.h`).
//!
//! bindgen runs over the shim header only, never over OMPL's C++ headers. The contract of every
//! function (statuses, message buffers, callbacks that must not unwind) is documented in that
//! header; the safe wrapper lives in the `motion` crate. The rest of these docs is the crate's
//! README, whose example runs as a doc test.
//!
#![doc = include_str!("../README.md")]
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]
#![allow(unsafe_code)]
#![allow(clippy::all)]
#![allow(missing_debug_implementations)]

include!(concat!(env!("OUT_DIR"), "/bindings.rs"));
