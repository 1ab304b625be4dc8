//! Tells the engine's tests whether the machine that builds them has AVX2, so the test that
//! compares the AVX2 loops with the baseline is ignored, with its reason, where they cannot run
//! (the engine itself chooses its copy at run time).
fn main() {
    println!("cargo::rustc-check-cfg=cfg(uq_host_avx2)");
    println!("cargo::rerun-if-changed=build.rs");
    #[cfg(any(target_arch = "x86_64", target_arch = "x86"))]
    if std::is_x86_feature_detected!("avx2") {
        println!("cargo::rustc-cfg=uq_host_avx2");
    }
}
