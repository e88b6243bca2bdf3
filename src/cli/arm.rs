//! `testbench arm`: a URDF's chain, tool pose, Jacobian, mass matrix and bias forces.

use super::{print_report, Failure, Format};
use crate::model::Arm;
use crate::report::arm::{arm_json, arm_text};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `testbench arm`.
#[derive(Args)]
pub struct ArmArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// The tool link (default: the last link of the chain).
    #[arg(long)]
    tool: Option<String>,
    /// Joint positions, one per movable joint in URDF order (rad or m); default zeros.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    q: Option<Vec<f64>>,
    /// Joint velocities, same order; default zeros.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    qd: Option<Vec<f64>>,
    /// Lock a movable joint off the chain to the tool at a position (rad or m), e.g.
    /// `--lock finger_joint1=0.02`; repeatable. The others are locked at 0, and mimic
    /// joints follow their master.
    #[arg(long, value_parser = lock_arg)]
    lock: Vec<(String, f64)>,
    /// A folder searched for `package://NAME/...` meshes (holding NAME/, or NAME itself);
    /// repeatable, searched before `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`'s `share/`
    #[arg(long = "package-path")]
    package_paths: Vec<std::path::PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// `JOINT=VALUE`.
fn lock_arg(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected JOINT=VALUE, got '{s}'"))?;
    let v: f64 = value
        .parse()
        .map_err(|_| format!("'{value}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("'{value}' is not a finite number"));
    }
    Ok((name.to_string(), v))
}

/// One value per movable joint, zeros by default.
fn joint_vector(arm: &Arm, name: &str, v: &Option<Vec<f64>>) -> Result<Vec<f64>, Failure> {
    let n = arm.dof();
    match v {
        None => Ok(vec![0.0; n]),
        Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v.clone()),
        Some(v) => {
            let names: Vec<&str> = arm.joints.iter().map(|j| j.name.as_str()).collect();
            Err(Failure::input(format!(
                "--{name}: expected {n} finite numbers (one per movable joint: {}), got {}",
                names.join(", "),
                v.len()
            )))
        }
    }
}

/// Runs the command.
pub fn arm(args: &ArmArgs) -> Result<u8, Failure> {
    let locked = args.lock.iter().cloned().collect();
    let arm = Arm::from_urdf_file_with(
        &args.urdf,
        args.tool.as_deref(),
        &locked,
        &args.package_paths,
    )?;
    let q = joint_vector(&arm, "q", &args.q)?;
    let qd = joint_vector(&arm, "qd", &args.qd)?;
    print_report(
        args.format,
        || arm_text(&arm, &q, &qd),
        || arm_json(&arm, &q, &qd),
    )?;
    Ok(0)
}
