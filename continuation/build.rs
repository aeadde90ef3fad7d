//! Links the system LAPACK and BLAS when the optional `lapack` feature is on
//! (nalgebra-lapack's `lapack-custom` leaves the choice of library to us).
fn main() {
    if std::env::var_os("CARGO_FEATURE_LAPACK").is_some() {
        println!("cargo:rustc-link-lib=lapack");
        println!("cargo:rustc-link-lib=blas");
    }
}
