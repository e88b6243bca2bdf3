//! Records the Rapier and rerun versions the binary is built with (from Cargo.lock) so
//! that results can say which physics engine produced them and which viewer opens them.

fn locked_version(lock: &str, name: &str) -> String {
    lock.split("[[package]]")
        .find(|p| p.contains(&format!("name = \"{name}\"\n")))
        .and_then(|p| p.lines().find_map(|l| l.strip_prefix("version = \"")))
        .map(|v| v.trim_end_matches('"').to_string())
        .unwrap_or_else(|| "unknown".into())
}

fn main() {
    println!("cargo:rerun-if-changed=Cargo.lock");
    let lock = std::fs::read_to_string("Cargo.lock").unwrap_or_default();
    for (env, name) in [
        ("TESTBENCH_RAPIER_VERSION", "rapier3d-f64"),
        ("TESTBENCH_RERUN_VERSION", "rerun"),
    ] {
        println!("cargo:rustc-env={env}={}", locked_version(&lock, name));
    }
}
