//! Tells the linker where libdener (and, with the "render" feature, libdener_render) is:
//!
//!  1. `DENER_LIB_DIR`: the directory holding libdener.so. libdener_render.so is looked for in
//!     `DENER_RENDER_LIB_DIR`, else in the same directory (an installed prefix has both in
//!     one libdir; a CMake build tree has them in two).
//!  2. Otherwise `pkg-config --libs dener` (the program named by `PKG_CONFIG`, default
//!     pkg-config), run as a plain command: std only, no pkg-config crate.
//!  3. Otherwise the linker's default search path (e.g. /usr/lib, /usr/local/lib).
//!
//! Every directory found is recorded as an rpath of this package's own test programs, so they
//! run without LD_LIBRARY_PATH, and is handed to direct dependents as `DEP_DENER_LIB_DIR`
//! (`links = "dener"`): cargo passes `rustc-link-arg` to this package's targets only, so the
//! `dener` crate's build script records the same rpath for its own tests.
use std::env;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    for var in [
        "DENER_LIB_DIR",
        "DENER_RENDER_LIB_DIR",
        "PKG_CONFIG",
        "PKG_CONFIG_PATH",
        "PKG_CONFIG_LIBDIR",
        "PKG_CONFIG_SYSROOT_DIR",
    ] {
        println!("cargo:rerun-if-env-changed={}", var);
    }
    let render = env::var_os("CARGO_FEATURE_RENDER").is_some();

    let mut dirs: Vec<PathBuf> = Vec::new();
    let mut libs: Vec<String> = Vec::new();
    if let Some(dir) = non_empty_var("DENER_LIB_DIR") {
        let dir = PathBuf::from(dir);
        require_library(&dir, "dener", "DENER_LIB_DIR");
        dirs.push(dir);
    } else if let Some((found_dirs, found_libs)) = pkg_config("dener") {
        dirs = found_dirs;
        libs = found_libs;
    } else {
        println!(
            "cargo:warning=dener-sys: neither DENER_LIB_DIR nor `pkg-config --libs dener` gave \
             libdener's directory; relying on the linker's default search path"
        );
    }
    add_unique(&mut libs, "dener");

    if render {
        if let Some(dir) = non_empty_var("DENER_RENDER_LIB_DIR") {
            let dir = PathBuf::from(dir);
            require_library(&dir, "dener_render", "DENER_RENDER_LIB_DIR");
            if !dirs.contains(&dir) {
                dirs.push(dir);
            }
        } else if let Some(dir) = non_empty_var("DENER_LIB_DIR") {
            require_library(
                Path::new(&dir),
                "dener_render",
                "DENER_LIB_DIR (set DENER_RENDER_LIB_DIR if libdener_render is elsewhere, \
                             or turn off the \"render\" feature)",
            );
        }
        add_unique(&mut libs, "dener_render");
    }

    let unix = env::var("CARGO_CFG_TARGET_FAMILY").map(|f| f == "unix").unwrap_or(false);
    for dir in &dirs {
        let dir = dir.to_str().unwrap_or_else(|| panic!("dener-sys: {:?} is not UTF-8", dir));
        println!("cargo:rustc-link-search=native={}", dir);
        if unix {
            // A comma would split the -Wl argument; such a directory gets no rpath.
            if dir.contains(',') {
                println!("cargo:warning=dener-sys: no rpath for {} (it contains a comma)", dir);
            } else {
                println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir);
            }
        }
    }
    for lib in &libs {
        println!("cargo:rustc-link-lib=dylib={}", lib);
    }
    if !dirs.is_empty() {
        let joined = env::join_paths(&dirs).expect("dener-sys: a library directory contains ':'");
        println!("cargo:lib_dir={}", joined.to_str().expect("UTF-8 checked above"));
    }
}

fn non_empty_var(name: &str) -> Option<OsString> {
    env::var_os(name).filter(|v| !v.is_empty())
}

fn add_unique(libs: &mut Vec<String>, lib: &str) {
    if !libs.iter().any(|l| l == lib) {
        libs.push(lib.to_string());
    }
}

/// Fails the build at once, with the reason, when a directory given by the user lacks the
/// library: better than a linker error about `-ldener` that does not name the variable.
fn require_library(dir: &Path, name: &str, source: &str) {
    let candidates = [format!("lib{}.so", name), format!("lib{}.dylib", name), format!("{}.lib", name)];
    if !candidates.iter().any(|file| dir.join(file).exists()) {
        panic!("dener-sys: {} = {} holds no lib{}.so", source, dir.display(), name);
    }
}

/// The -L directories and -l names of `pkg-config --libs <package>`, or None when the program
/// is missing or does not know the package.
fn pkg_config(package: &str) -> Option<(Vec<PathBuf>, Vec<String>)> {
    let program = non_empty_var("PKG_CONFIG").unwrap_or_else(|| OsString::from("pkg-config"));
    let output = Command::new(&program).args(["--libs", package]).output().ok()?;
    if !output.status.success() {
        return None;
    }
    let text = String::from_utf8(output.stdout).ok()?;
    let mut dirs = Vec::new();
    let mut libs = Vec::new();
    for token in text.split_whitespace() {
        if let Some(dir) = token.strip_prefix("-L") {
            dirs.push(PathBuf::from(dir));
        } else if let Some(lib) = token.strip_prefix("-l") {
            add_unique(&mut libs, lib);
        } else {
            println!("cargo:warning=dener-sys: ignoring `{}` from pkg-config --libs {}", token, package);
        }
    }
    Some((dirs, libs))
}
