//! Forward kinematics against AUBO's own closed form, the Jacobian against finite
//! differences, FK∘IK over the workspace, and the refusal of singular poses.

use nalgebra::{Matrix4, Vector3};
use proptest::prelude::*;

use super::*;

fn arm() -> Arm {
    Arm::aubo_i5([0.0; 3], 175f64.to_radians(), 0.02)
}

/// `aubo_forward` of AuboRobot/aubo_robot, aubo_kinematics/src/kinematics.cpp, transcribed
/// term by term: base to flange.
fn aubo_forward(q: &Joints) -> Matrix4<f64> {
    let (q1, q2, q3, q4, q5, q6) = (q[0], q[1], q[2], q[3], q[4], q[5]);
    let (c1, c2, c4, c5, c6) = (q1.cos(), q2.cos(), q4.cos(), q5.cos(), q6.cos());
    let c23 = (q2 - q3).cos();
    let c234 = (q2 - q3 + q4).cos();
    let c2345 = (q2 - q3 + q4 - q5).cos();
    let c2345p = (q2 - q3 + q4 + q5).cos();
    let (s1, s2, s4, s5, s6) = (q1.sin(), q2.sin(), q4.sin(), q5.sin(), q6.sin());
    let s23 = (q2 - q3).sin();
    let s234 = (q2 - q3 + q4).sin();
    let (a2, a3, d1, d2, d5, d6) = (0.408, 0.376, 0.122, 0.1215, 0.1025, 0.094);
    Matrix4::new(
        -c6 * s1 * s5 + c1 * (c234 * c5 * c6 - s234 * s6),
        s1 * s5 * s6 - c1 * (c4 * c6 * s23 + c23 * c6 * s4 + c234 * c5 * s6),
        c5 * s1 + c1 * c234 * s5,
        (d2 + c5 * d6) * s1 - c1 * (a2 * s2 + (a3 + c4 * d5) * s23 + c23 * d5 * s4 - c234 * d6 * s5),
        c234 * c5 * c6 * s1 + c1 * c6 * s5 - s1 * s234 * s6,
        -c6 * s1 * s234 - (c234 * c5 * s1 + c1 * s5) * s6,
        -c1 * c5 + c234 * s1 * s5,
        -c1 * (d2 + c5 * d6) - s1 * (a2 * s2 + (a3 + c4 * d5) * s23 + c23 * d5 * s4 - c234 * d6 * s5),
        c5 * c6 * s234 + c234 * s6,
        c234 * c6 - c5 * s234 * s6,
        s234 * s5,
        d1 + a2 * c2 + a3 * c23 + d5 * c234 + d6 * c2345 / 2.0 - d6 * c2345p / 2.0,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn max_diff(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).amax()
}

#[test]
fn the_zero_pose_by_hand() {
    // Straight up: the flange at (0, −(d2 + d6), d1 + a2 + a3 + d5), its z axis along −y.
    let f = arm().flange(&[0.0; 6]);
    let p = f.translation.vector;
    assert!((p - Vector3::new(0.0, -0.2155, 1.0085)).amax() < 1e-12, "{p}");
    let z = f.rotation * Vector3::z();
    assert!((z - Vector3::new(0.0, -1.0, 0.0)).amax() < 1e-12, "{z}");
}

#[test]
fn known_poses_match_aubos_closed_form() {
    let poses: [Joints; 5] = [
        [0.0; 6],
        [FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.3, -0.5, 1.2, 0.4, 1.0, -0.7],
        [-2.0, 1.1, -0.3, 2.5, -1.4, 3.0],
        // The default profile's seed (`profile::arm`, above the core).
        [-0.0038, 1.3732, 1.0985, -1.8455, FRAC_PI_2, 1.567],
    ];
    for q in poses {
        let d = max_diff(&arm().flange(&q).to_homogeneous(), &aubo_forward(&q));
        assert!(d < 1e-12, "{q:?}: {d}");
    }
}

#[test]
fn the_jacobian_is_the_derivative_of_the_pose() {
    let a = Arm::aubo_i5([0.01, -0.02, 0.12], 3.0, 0.0);
    let q = [0.3, -0.5, 1.2, 0.4, 1.0, -0.7];
    let j = a.jacobian(&q);
    let h = 1e-6;
    for i in 0..6 {
        let mut qp = q;
        qp[i] += h;
        let mut qm = q;
        qm[i] -= h;
        let v = (a.tcp(&qp).translation.vector - a.tcp(&qm).translation.vector) / (2.0 * h);
        let w = (a.tcp(&qp).rotation * a.tcp(&qm).rotation.inverse()).scaled_axis() / (2.0 * h);
        for k in 0..3 {
            assert!((j[(k, i)] - v[k]).abs() < 1e-7, "linear {k},{i}");
            assert!((j[(k + 3, i)] - w[k]).abs() < 1e-7, "angular {k},{i}");
        }
    }
}

#[test]
fn singular_poses_are_refused() {
    let a = arm();
    // Wrist singularity: q5 = 0 lines up the axes of joints 4 and 6.
    let wrist = [0.3, -0.5, 1.2, 0.4, 0.0, -0.7];
    // Elbow singularity: q3 = 0 stretches the arm.
    let elbow = [0.3, 0.2, 0.0, 0.4, 1.0, -0.7];
    for q in [wrist, elbow] {
        assert!(a.sigma_min(&q) < 1e-9, "{q:?}");
        assert!(matches!(a.check_singularity(&q), Err(IkError::Singular { .. })));
        let mut seed = q;
        seed[1] += 0.01;
        let r = a.ik(&a.tcp(&q), &seed);
        assert!(
            matches!(r, Err(IkError::Singular { .. }) | Err(IkError::NotReached { .. })),
            "{q:?}: {r:?}"
        );
    }
    // Out of reach (2 m up) and not finite.
    let far = Isometry3::translation(0.0, 0.0, 2.0);
    assert!(matches!(a.ik(&far, &[0.1; 6]), Err(IkError::NotReached { .. })));
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.5);
    assert_eq!(a.ik(&nan, &[0.1; 6]), Err(IkError::NotFinite));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// FK∘IK is the identity over the workspace: any regular configuration's pose is found
    /// again from a seed 0.05 rad away, and the joints come back too.
    #[test]
    fn fk_ik_is_the_identity(q in prop::array::uniform6(-2.8f64..2.8), dq in prop::array::uniform6(-0.05f64..0.05)) {
        let a = Arm::aubo_i5([0.0, 0.0, 0.12], 175f64.to_radians(), 0.02);
        prop_assume!(a.sigma_min(&q) > 0.08);
        let target = a.tcp(&q);
        let mut seed = q;
        for (s, d) in seed.iter_mut().zip(dq) {
            *s += d;
        }
        let got = a.ik(&target, &seed).unwrap();
        let back = a.tcp(&got);
        prop_assert!((back.translation.vector - target.translation.vector).norm() < 1e-9);
        prop_assert!((back.rotation * target.rotation.inverse()).angle() < 1e-9);
        for (g, w) in got.iter().zip(q) {
            prop_assert!((g - w).abs() < 1e-6, "{:?} vs {:?}", got, q);
        }
    }
}
