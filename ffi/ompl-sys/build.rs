//! Builds Relay's C++17 shim over the system OMPL and generates bindings to the shim's C header.
//!
//! Order (libgit2-sys / zstd-sys style): environment overrides, then pkg-config, then the shim
//! with `cc` (C++17, hidden visibility), then bindgen over `shim/ompl_shim.h` only. Cargo reruns
//! this script when it, the shim's two files or one of the variables below change.
//!
//! Environment:
//! - `OMPL_SYS_NO_PKG_CONFIG=1`: skip pkg-config; then `OMPL_SYS_INCLUDE_DIR` (OMPL headers),
//!   `OMPL_SYS_EIGEN_INCLUDE_DIR` and `OMPL_SYS_LIB_DIR` say where things are.
//!
//! A missing OMPL or libclang is one `cargo::error` line naming the Debian package, as in kdl-sys.
use std::env;
use std::path::PathBuf;

const DEBIAN_HINT: &str = "install the Debian package libompl-dev (apt-get install libompl-dev)";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=shim/ompl_shim.h");
    println!("cargo:rerun-if-changed=shim/ompl_shim.cpp");
    for var in [
        "OMPL_SYS_NO_PKG_CONFIG",
        "OMPL_SYS_INCLUDE_DIR",
        "OMPL_SYS_EIGEN_INCLUDE_DIR",
        "OMPL_SYS_LIB_DIR",
    ] {
        println!("cargo:rerun-if-env-changed={var}");
    }

    let found = if env::var_os("OMPL_SYS_NO_PKG_CONFIG").is_some() {
        manual_config()
    } else {
        probe_pkg_config()
    };
    let includes = match found {
        Ok(includes) => includes,
        Err(reason) => {
            // `cargo::error` prints exactly this line and fails the build without a backtrace.
            println!("cargo::error=ompl-sys: {reason}: {DEBIAN_HINT}");
            return;
        }
    };

    let mut build = cc::Build::new();
    build
        .cpp(true)
        .file("shim/ompl_shim.cpp")
        .includes(&includes)
        // ompl.pc forces -std=c++14; we never pass its cflags through, so C++17 wins.
        .flag("-std=c++17")
        // The shim's symbols (and the OMPL/Boost template code instantiated in it) stay out of
        // the dynamic symbol table of whatever links it, as in kdl-sys (zstd-rs#58): the C ABI
        // is linked statically, and another copy of the same inline code elsewhere cannot clash.
        .flag_if_supported("-fvisibility=hidden")
        .flag_if_supported("-Wno-deprecated-copy")
        .flag_if_supported("-Wno-unused-parameter")
        .flag_if_supported("-Wno-deprecated-declarations")
        .warnings(false);
    build.compile("relay_ompl_shim");

    let bindings = bindgen::Builder::default()
        .header("shim/ompl_shim.h")
        .allowlist_function("ompl_shim_.*")
        .allowlist_type("ompl_shim_.*")
        .allowlist_var("OMPL_SHIM_.*")
        .layout_tests(false)
        .default_macro_constant_type(bindgen::MacroTypeVariation::Signed)
        .derive_default(true)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()))
        .generate();
    match bindings {
        Ok(b) => {
            let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
            b.write_to_file(out.join("bindings.rs"))
                .expect("ompl-sys: cannot write bindings.rs to OUT_DIR");
        }
        Err(e) => println!(
            "cargo::error=ompl-sys: bindgen failed on shim/ompl_shim.h ({e}); it needs libclang: \
             install the Debian package libclang-dev"
        ),
    }
}

/// Finds OMPL with pkg-config. Debian's `ompl.pc` has two traps: its `Cflags` force
/// `-std=c++14` and its `Libs` carry a bogus `-L_link_dirs-NOTFOUND`; we take only the include
/// paths and emit the link lines ourselves, dropping the bogus directory.
fn probe_pkg_config() -> Result<Vec<PathBuf>, String> {
    let lib = pkg_config::Config::new()
        .range_version("1.5".."1.6")
        .cargo_metadata(false)
        .probe("ompl")
        .map_err(|e| {
            format!(
                "the system OMPL 1.5 was not found by pkg-config ({})",
                first_line(&e.to_string())
            )
        })?;
    for dir in &lib.link_paths {
        if dir.exists() && !is_system_dir(dir) {
            println!("cargo:rustc-link-search=native={}", dir.display());
        }
    }
    for name in &lib.libs {
        println!("cargo:rustc-link-lib={name}");
    }
    // Absolute library paths (Boost) in Libs end up in link_files.
    for file in &lib.link_files {
        if let (Some(dir), Some(stem)) = (file.parent(), file.file_stem()) {
            let stem = stem.to_string_lossy();
            let name = stem.strip_prefix("lib").unwrap_or(&stem);
            if !is_system_dir(dir) {
                println!("cargo:rustc-link-search=native={}", dir.display());
            }
            println!("cargo:rustc-link-lib={name}");
        }
    }
    let mut includes = lib.include_paths.clone();
    if let Ok(eigen) = pkg_config::Config::new()
        .cargo_metadata(false)
        .probe("eigen3")
    {
        includes.extend(eigen.include_paths);
    }
    println!(
        "cargo:include={}",
        includes
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(":")
    );
    println!("cargo:version={}", lib.version);
    Ok(includes)
}

fn manual_config() -> Result<Vec<PathBuf>, String> {
    let include = env::var_os("OMPL_SYS_INCLUDE_DIR")
        .map(PathBuf::from)
        .ok_or("OMPL_SYS_NO_PKG_CONFIG is set but OMPL_SYS_INCLUDE_DIR is not")?;
    let eigen = env::var_os("OMPL_SYS_EIGEN_INCLUDE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/include/eigen3"));
    if let Some(dir) = env::var_os("OMPL_SYS_LIB_DIR") {
        println!(
            "cargo:rustc-link-search=native={}",
            PathBuf::from(dir).display()
        );
    }
    println!("cargo:rustc-link-lib=ompl");
    Ok(vec![include, eigen])
}

fn is_system_dir(dir: &std::path::Path) -> bool {
    let s = dir.to_string_lossy();
    s == "/usr/lib" || s == "/lib" || s.contains("NOTFOUND")
}

fn first_line(s: &str) -> &str {
    s.lines().find(|l| !l.trim().is_empty()).unwrap_or(s).trim()
}
