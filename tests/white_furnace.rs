//! White furnace: a clear stone in a uniform environment must vanish (every pixel 1 within
//! noise) at every index, with polarization on and off, isotropic or birefringent: energy is
//! never created or lost at an interface. A loss (a dropped branch, a missing weight) or a gain
//! (a double-counted one) shows as a mean off 1.

mod common;

fn furnace(material: &str, polarization: &str, cut: &str) -> (f64, f64) {
    let toml = common::furnace_toml(&format!("style = \"{cut}\""), material, polarization);
    let (_, stokes) = common::render(&toml, 16);
    let (_, mean, sigma) = common::pixel_means(&stokes);
    (mean, sigma)
}

#[test]
fn clear_stones_vanish_in_a_uniform_environment() {
    for (material, cut) in [
        ("n = 1.0001", "round-brilliant"),
        ("n = 1.5", "emerald"),
        ("n = 2.417", "round-brilliant"),
        ("n = 4.0", "emerald"),
        ("n_o = 1.658\nn_e = 1.486\naxis_polar_deg = 40.0", "emerald"),
    ] {
        for polarization in ["off", "on"] {
            let (mean, sigma) = furnace(material, polarization, cut);
            assert!(
                (mean - 1.0).abs() < 4.0 * sigma + 2e-4,
                "{material} ({cut}), polarization {polarization}: {mean} ± {sigma}"
            );
            assert!(sigma < 0.01, "{material}: too noisy to test ({sigma})");
        }
    }
}
