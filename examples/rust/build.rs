//! cargo hands a dependency's rustc-link-arg to that dependency's own targets only, so the rpath
//! dener-sys records for its tests does not reach this program. Record it here when the library
//! was given by directory (DENER_LIB_DIR / DENER_RENDER_LIB_DIR, as dener-sys reads them); an
//! installed libdener on the loader's default path needs nothing.
fn main() {
    for var in ["DENER_LIB_DIR", "DENER_RENDER_LIB_DIR"] {
        println!("cargo:rerun-if-env-changed={}", var);
        if let Some(dir) = std::env::var_os(var).filter(|d| !d.is_empty()) {
            println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.to_str().expect("UTF-8 library directory"));
        }
    }
}
