//! The one palette of the figures and the recordings, so that a curve has the same colour
//! in `plots/` and in the rerun viewer: matplotlib's first four colours and its grey, and
//! the 3D scene's two materials.

/// A colour, 8 bits per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// First series: measured quantities (`f_s`, `x`, `|S_ff|`).
pub const BLUE: Rgb = Rgb(31, 119, 180);
/// Second series: commands and bounds (`f_d`, `x_d`, `1/|W1|`).
pub const ORANGE: Rgb = Rgb(255, 127, 14);
/// Third series, and cases that passed.
pub const GREEN: Rgb = Rgb(44, 160, 44);
/// Fourth series, errors, and cases that failed.
pub const RED: Rgb = Rgb(214, 39, 40);
/// References and secondary readings.
pub const GREY: Rgb = Rgb(127, 127, 127);
/// The arm's links in 3D.
pub const LINK: Rgb = Rgb(160, 170, 185);
/// The contact body in 3D.
pub const BODY: Rgb = Rgb(205, 170, 110);

/// Colours for `n` series in turn.
pub const SERIES: [Rgb; 5] = [BLUE, ORANGE, GREEN, RED, GREY];

/// Colours for an arm's joints in turn: matplotlib's ten, so that the joints of a 7-DoF
/// (or 10-DoF) arm each have their own.
pub const JOINTS: [Rgb; 10] = [
    BLUE,
    ORANGE,
    GREEN,
    RED,
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    GREY,
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_joint_of_a_ten_joint_arm_has_its_own_colour() {
        for (i, a) in JOINTS.iter().enumerate() {
            assert!(JOINTS[i + 1..].iter().all(|b| b != a), "joint {i}");
        }
    }
}
