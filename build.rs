//! Link options of the `bifur` executable.
//!
//! On Linux with the GNU toolchain the executable is linked as a position-dependent
//! executable (`-no-pie`) with lazy symbol binding (`-z lazy`). `bifur critical` is a
//! short process (about 10 ms), and its start-up is a tenth of it: a position-independent
//! executable has the dynamic loader apply 7,700 relocations and bind all 140 imported
//! symbols before `main`, and touches 24-29 more pages (243 against 272 page faults for
//! `bifur critical`). Measured in alternating blocks of whole processes: a start-up that
//! fails at argument checking took 2.78 against 3.01 ms (median of 10 blocks of 50).
//! The cost is the executable's own address randomization (shared libraries, stack and
//! heap are still randomized), which a numerical tool without network input can spare.
//! Only the binaries are affected (`cargo:rustc-link-arg-bins`), not the tests,
//! benchmarks or the library crates.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let env = std::env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
    if os == "linux" && env == "gnu" {
        println!("cargo:rustc-link-arg-bins=-no-pie");
        println!("cargo:rustc-link-arg-bins=-Wl,-z,lazy");
    }
}
