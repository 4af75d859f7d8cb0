//! The straight, massless, elastic line (the paper's eqs. 13-17), with the
//! exact Hooke's law of a uniform bar: l = l0 (1 + T / EA).

/// Elastic line: tension of a straight massless cable of unstrained length
/// `l0` stretched to `chord` (N), T = EA (chord - l0) / l0.
#[must_use]
pub fn line_tension(chord: f64, l0: f64, ea: f64) -> f64 {
    ea * (chord - l0) / l0
}

/// Elastic line: the unstrained length that carries tension `tension` over
/// `chord` (m), l0 = chord / (1 + T / EA).
#[must_use]
pub fn line_unstrained_length(chord: f64, tension: f64, ea: f64) -> f64 {
    chord / (1.0 + tension / ea)
}

/// Potential (strain) energy of a straight elastic cable (J): EA (l - l0)^2 / (2 l0)
/// when taut, zero when slack.
#[must_use]
pub fn line_potential(chord: f64, l0: f64, ea: f64) -> f64 {
    let stretch = (chord - l0).max(0.0);
    0.5 * ea * stretch * stretch / l0
}
