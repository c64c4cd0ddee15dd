//! The Riccati solver against problems with known solutions, on random
//! stabilizable systems, and on problems with no stabilizing solution.

use approx::assert_relative_eq;
use f16_control::{ControlError, RiccatiSettings, lqr, solve_care};
use faer::prelude::*;
use faer::{Mat, mat};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn scalar_problem_matches_the_quadratic_formula() {
    // 2 a P - P^2 b^2 / r + q = 0  =>  P = r (a + sqrt(a^2 + b^2 q / r)) / b^2.
    for &(a, b, q, r) in &[
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.1),
        (5.0, 2.0, 0.0, 4.0),
    ] {
        let sol = lqr(
            mat![[a]].as_ref(),
            mat![[b]].as_ref(),
            mat![[q]].as_ref(),
            mat![[r]].as_ref(),
        )
        .unwrap();
        let f64_a: f64 = a;
        let p = r * (f64_a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert_relative_eq!(sol.p[(0, 0)], p, max_relative = 1e-12);
        assert_relative_eq!(sol.k[(0, 0)], b * p / r, max_relative = 1e-12);
        assert!(sol.closed_loop_eigenvalues[0].re < 0.0);
    }
}

#[test]
fn double_integrator_has_the_textbook_gain() {
    // x'' = u, Q = I, R = 1: P = [[sqrt 3, 1], [1, sqrt 3]], K = [1, sqrt 3].
    let sol = lqr(
        mat![[0.0, 1.0], [0.0, 0.0]].as_ref(),
        mat![[0.0], [1.0]].as_ref(),
        mat![[1.0, 0.0], [0.0, 1.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap();
    let s3 = 3f64.sqrt();
    assert_relative_eq!(sol.p[(0, 0)], s3, max_relative = 1e-13);
    assert_relative_eq!(sol.p[(0, 1)], 1.0, max_relative = 1e-13);
    assert_relative_eq!(sol.p[(1, 1)], s3, max_relative = 1e-13);
    assert_relative_eq!(sol.k[(0, 0)], 1.0, max_relative = 1e-13);
    assert_relative_eq!(sol.k[(0, 1)], s3, max_relative = 1e-13);
    assert!(sol.relative_residual < 1e-14, "{}", sol.relative_residual);
}

#[test]
fn uncontrollable_unstable_mode_is_not_stabilizable() {
    let e = lqr(
        mat![[1.0, 0.0], [0.0, -1.0]].as_ref(),
        mat![[0.0], [1.0]].as_ref(),
        mat![[1.0, 0.0], [0.0, 1.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(e, ControlError::NotStabilizable { re, .. } if (re - 1.0).abs() < 1e-12),
        "{e}"
    );
}

#[test]
fn unweighted_integrator_is_not_detectable() {
    // A = 0, Q = 0: the Hamiltonian has a double eigenvalue at 0 and the
    // only solution P = 0 leaves the closed loop at 0.
    let e = lqr(
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
        mat![[0.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(matches!(e, ControlError::NotDetectable { .. }), "{e}");
}

#[test]
fn bad_weights_are_rejected_by_name() {
    let a = mat![[0.0, 1.0], [0.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    let q = mat![[1.0, 0.0], [0.0, 1.0]];
    let e = lqr(a.as_ref(), b.as_ref(), q.as_ref(), mat![[0.0]].as_ref()).unwrap_err();
    assert!(
        matches!(e, ControlError::Definiteness { matrix: "R", .. }),
        "{e}"
    );
    let e = lqr(
        a.as_ref(),
        b.as_ref(),
        mat![[1.0, 0.0], [0.0, -1.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(e, ControlError::Definiteness { matrix: "Q", .. }),
        "{e}"
    );
    let e = lqr(
        a.as_ref(),
        b.as_ref(),
        mat![[1.0, 2.0], [0.0, 1.0]].as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(e, ControlError::NotSymmetric { matrix: "Q", .. }),
        "{e}"
    );
    let e = lqr(
        a.as_ref(),
        mat![[0.0, 1.0]].as_ref(),
        q.as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(e, ControlError::Dimension { matrix: "B", .. }),
        "{e}"
    );
    let e = lqr(
        mat![[f64::NAN, 1.0], [0.0, 0.0]].as_ref(),
        b.as_ref(),
        q.as_ref(),
        mat![[1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ControlError::NonFinite {
                matrix: "A",
                row: 0,
                col: 0
            }
        ),
        "{e}"
    );
}

/// A random system of `n` states and `m` inputs with entries of scale
/// `spread`, and weights `Q = C^T C + q0 I`, `R = D D^T + I`.
fn random_problem(seed: u64, n: usize, m: usize, spread: f64) -> [Mat<f64>; 4] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = |s: f64| rng.random_range(-s..s);
    let a = Mat::from_fn(n, n, |_, _| u(spread));
    let b = Mat::from_fn(n, m, |_, _| u(1.0));
    let c = Mat::from_fn(n, n, |_, _| u(1.0));
    let d = Mat::from_fn(m, m, |_, _| u(1.0));
    let q = c.transpose() * &c + Mat::<f64>::identity(n, n) * faer::Scale(0.1);
    let r = &d * d.transpose() + Mat::<f64>::identity(m, m);
    [a, b, q, r]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random B is full rank with probability one, so (A, B) is controllable
    /// and (A, Q) observable (Q > 0); a single input driving ten states can
    /// still make the problem ill-conditioned, so the residual is judged
    /// against the condition number `kappa(P) = ||P||_F / lambda_min(P)`, the
    /// accuracy a backward-stable solve can promise.
    #[test]
    fn random_stabilizable_systems_solve_to_a_small_residual(
        seed in any::<u64>(), n in 1_usize..=10, m in 1_usize..=4, spread in 0.1_f64..10.0,
    ) {
        let [a, b, q, r] = random_problem(seed, n, m.min(n), spread);
        let settings = RiccatiSettings { residual_tolerance: 1.0, ..RiccatiSettings::default() };
        let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &settings).unwrap();
        // Residual recomputed here, independently of the solver.
        let g = &b * r.partial_piv_lu().solve(b.transpose());
        let atp = a.transpose() * &sol.p;
        let res = &atp + atp.transpose() - &sol.p * &g * &sol.p + &q;
        let scale = q.norm_l2() + 2.0 * atp.norm_l2();
        prop_assert!(sol.min_eigenvalue_p > 0.0);
        let kappa = sol.p.norm_l2() / sol.min_eigenvalue_p;
        prop_assert!(
            res.norm_l2() <= 1e-13 * kappa.max(1.0) * scale,
            "residual {} scale {} kappa {}", res.norm_l2(), scale, kappa
        );
        prop_assert!((&sol.p - sol.p.transpose()).norm_l2() <= 1e-14 * sol.p.norm_l2());
        let a_cl = &a - &b * &sol.k;
        for l in a_cl.eigenvalues().unwrap() {
            prop_assert!(l.re < 0.0);
        }
    }

    /// With as many inputs as states the problem is well conditioned and the
    /// default settings (relative residual <= 1e-9) must accept it.
    #[test]
    fn fully_actuated_systems_meet_the_default_tolerance(
        seed in any::<u64>(), n in 1_usize..=8, spread in 0.1_f64..10.0,
    ) {
        let [a, b, q, r] = random_problem(seed, n, n, spread);
        let sol = lqr(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        prop_assert!(sol.relative_residual <= 1e-12, "{}", sol.relative_residual);
    }
}

/// The solver's intended size limit: 20 states, 3 inputs.
#[test]
fn twenty_states_solve_to_a_small_residual() {
    for seed in 0..3 {
        let [a, b, q, r] = random_problem(seed, 20, 3, 1.0);
        let settings = RiccatiSettings {
            residual_tolerance: 1.0,
            ..RiccatiSettings::default()
        };
        let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &settings).unwrap();
        let kappa = sol.p.norm_l2() / sol.min_eigenvalue_p;
        assert!(
            sol.relative_residual <= 1e-13 * kappa.max(1.0),
            "seed {seed}: residual {:e}, kappa {kappa:e}",
            sol.relative_residual
        );
        assert!(sol.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));
        println!(
            "n = 20, seed {seed}: residual {:.1e}, kappa(P) {kappa:.1e}, {} sign iterations, {} Newton-Kleinman steps",
            sol.relative_residual, sol.sign_iterations, sol.newton_kleinman_steps
        );
    }
}
