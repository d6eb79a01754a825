//! White furnace: a clear stone in a uniform environment must vanish (every pixel 1 within
//! noise) at every index, with polarization on and off, isotropic or birefringent: energy is
//! never created or lost at an interface. A loss (a dropped branch, a missing weight) or a gain
//! (a double-counted one) shows as a mean off 1.

mod common;

fn furnace(material: &str, polarization: &str, cut: &str) -> (f64, f64) {
    let toml = format!(
        r#"
[render]
width = 32
height = 32
max_depth = 1000
polarization = "{polarization}"
[camera]
position_mm = [0.0, -30.0, 20.0]
look_at_mm = [0.0, 0.0, 0.0]
fov_deg = 25.0
[[gem]]
size_mm = 10.0
rotation_deg = [10.0, 20.0, 30.0]
[gem.cut]
style = "{cut}"
[gem.material]
{material}
[lighting.dome]
model = "iso"
zenith = [1.0, 1.0, 1.0]
ground = [1.0, 1.0, 1.0]
head_shadow_deg = 0.0
"#
    );
    let (_, stokes) = common::render(&toml, 16);
    let v: Vec<f64> = stokes
        .iter()
        .flat_map(|p| [p[0] as f64, p[4] as f64, p[8] as f64])
        .collect();
    common::mean_and_sigma(&v)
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
