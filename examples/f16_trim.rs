//! Trims the F-16 at a user-given speed and altitude and prints the trim and
//! the eigenvalues of the linear model there.
//!
//! ```text
//! cargo run --example f16_trim -- [VT_FTPS] [ALT_FT] [stevens|stevens-nasa|morelli]
//! ```
//! Defaults: 502 ft/s, 1000 ft, Stevens tables (the benchmark's design point).

use rpas_c2::f16::{
    AeroModel, F16, LinearizeSettings, NUM_STATES, TrimSettings, TrimTarget, idx, linearize, trim,
};

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let vt_ftps: f64 = args.next().map_or(Ok(502.0), |s| s.parse())?;
    let alt_ft: f64 = args.next().map_or(Ok(1000.0), |s| s.parse())?;
    let aero: AeroModel = args.next().map_or(Ok(AeroModel::Stevens), |s| s.parse())?;

    let model = F16::with_aero(aero);
    let t = trim(
        &model,
        &TrimTarget::wings_level(vt_ftps, alt_ft),
        &TrimSettings::default(),
    )?;
    println!("Wings-level trim, {aero} aerodynamics, {vt_ftps} ft/s at {alt_ft} ft");
    println!("  alpha_rad    = {:.10}", t.state.alpha_rad);
    println!("  theta_rad    = {:.10}", t.state.theta_rad);
    println!("  throttle     = {:.10}", t.control.throttle);
    println!("  elevator_deg = {:.10}", t.control.elevator_deg);
    println!("  power        = {:.10}", t.state.power);
    println!(
        "  residual norm {:.3e} after {} iterations",
        t.residual_norm, t.iterations
    );

    let lin = linearize(&model, &t.x(), &t.u(), &LinearizeSettings::default())?;
    let print_modes = |name: &str, states: &[usize]| {
        let n = states.len();
        let sub =
            rpas_c2::f16::nalgebra::DMatrix::from_fn(n, n, |i, j| lin.a[(states[i], states[j])]);
        let mut eig: Vec<_> = sub.complex_eigenvalues().iter().copied().collect();
        eig.sort_by(|a, b| a.re.total_cmp(&b.re));
        println!("{name} eigenvalues:");
        for e in eig {
            println!("  {:+.6} {:+.6}i", e.re, e.im);
        }
    };
    print_modes(
        "Longitudinal (vt, alpha, theta, q, power)",
        &[idx::VT, idx::ALPHA, idx::THETA, idx::Q, idx::POWER],
    );
    print_modes(
        "Lateral-directional (beta, phi, p, r)",
        &[idx::BETA, idx::PHI, idx::P, idx::R],
    );
    let all: Vec<usize> = (0..NUM_STATES).collect();
    print_modes("Full 13-state A", &all);
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
