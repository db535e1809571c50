//! A standard normal draw, shared by weight initialisation and proxy
//! re-initialisation so both consume the generator the same way.

use rand::Rng;

/// A standard normal draw (Box-Muller).
pub fn gaussian(rng: &mut impl Rng) -> f32 {
    let u1: f32 = rng.random_range(1e-7..1.0);
    let u2: f32 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}
