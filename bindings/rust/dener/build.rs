//! Records libdener's directory (found by dener-sys's build script, which hands it over as
//! DEP_DENER_LIB_DIR) as an rpath of this package's own tests and doc tests, so they run without
//! LD_LIBRARY_PATH. cargo passes a build script's rustc-link-arg to that package's targets only:
//! a program that uses this crate and a libdener outside the loader's default paths records the
//! rpath itself (see examples/rust/build.rs) or runs with LD_LIBRARY_PATH.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let unix = std::env::var("CARGO_CFG_TARGET_FAMILY").map(|f| f == "unix").unwrap_or(false);
    if let (true, Some(dirs)) = (unix, std::env::var_os("DEP_DENER_LIB_DIR")) {
        for dir in std::env::split_paths(&dirs) {
            if let Some(dir) = dir.to_str().filter(|d| !d.contains(',')) {
                println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir);
            }
        }
    }
}
