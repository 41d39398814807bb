//! The shipped arm models as chains, for the unit tests that need a real arm.

use std::path::PathBuf;

use crate::chain::Chain;

/// The Panda, the Jaco2 (7 DOF) and the LR Mate, base link to tool, from `assets/robots/`.
pub(crate) fn arms() -> Vec<Chain> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots");
    [
        ("panda.urdf", "panda_link0", "panda_hand_tcp"),
        (
            "jaco2_7dof.urdf",
            "j2s7s300_link_base",
            "j2s7s300_end_effector",
        ),
        ("lrmate200ic.urdf", "base_link", "tool0"),
    ]
    .iter()
    .map(|(file, base, tip)| Chain::from_urdf_file(dir.join(file), base, tip).unwrap())
    .collect()
}
