//! Arbitrary text through the URDF loader and, on success, through the model's
//! kinematics and dynamics: errors are fine, panics and hangs are not.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbench::model::Arm;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(arm) = Arm::from_urdf_str(text, None, "fuzz.urdf") {
            let q = vec![0.0; arm.dof()];
            let _ = arm.mass_matrix(&q);
            let _ = arm.jacobian(&q);
            let _ = arm.inverse_dynamics(&q, &q, &q);
        }
    }
});
