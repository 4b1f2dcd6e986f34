//! Linear potential-flow sloshing in a 2-D rectangular tank: natural frequencies (the
//! paper's Eq. 12) and the forced sway and roll responses, the references of the free-decay and
//! linear-sway cases (`../shared/reference/README.md`; Faltinsen & Timokha 2009, ch. 4–5).
//!
//! Tank frame, walls at x = ∓L/2, s = x + L/2 the distance from the left wall, tank
//! displacement x_T(t) = A sin ωt. The elevation above the still level is
//! ζ(s, t) = Σ_{n odd} β_n(t) cos(k_n s) with β̈_n + ω_n² β_n = K_n ẍ_T(t),
//! K_n = (4/(nπ)) tanh(k_n D).

use std::f64::consts::PI;

/// How the forced motion starts; the transient differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// The fluid at rest relative to the tank at t = 0, moving rigidly with the tank's
    /// velocity Aω. This is how the engine starts (tank frame, particles at rest, inertial
    /// force −ẍ_T): β_n = K_n A ω²/(ω² − ω_n²) [sin ωt − (ω/ω_n) sin ω_n t].
    RestInTank,
    /// The fluid at rest in the inertial frame, the tank starting impulsively with velocity
    /// Aω: β_n = K_n A ω²/(ω² − ω_n²) [sin ωt − (ω_n/ω) sin ω_n t].
    RestInInertialFrame,
}

/// A rectangular tank of width `length` holding water of still depth `depth`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RectangularTank {
    /// Tank width L \[m\].
    pub length: f64,
    /// Still depth D \[m\].
    pub depth: f64,
    /// Gravity g [m/s²].
    pub gravity: f64,
}

impl RectangularTank {
    /// Wavenumber k_n = nπ/L of mode n.
    pub fn wavenumber(&self, n: u32) -> f64 {
        f64::from(n) * PI / self.length
    }

    /// Natural angular frequency ω_n = √(g k_n tanh(k_n D)) (the paper's Eq. 12).
    pub fn natural_frequency(&self, n: u32) -> f64 {
        let k = self.wavenumber(n);
        (self.gravity * k * (k * self.depth).tanh()).sqrt()
    }

    /// Elevation ζ(s, t) above the still level at distance `s` from the left wall for sway
    /// x_T = A sin ωt, summed over the first `odd_modes` odd modes.
    pub fn sway_elevation(
        &self,
        s: f64,
        t: f64,
        amplitude: f64,
        omega: f64,
        start: Start,
        odd_modes: u32,
    ) -> f64 {
        self.forced_elevation(s, t, omega, start, odd_modes, |_| amplitude)
    }

    /// The surface elevation per unit modal displacement of odd mode n under a horizontal
    /// forcing, gₙ = 4 tanh(kₙD)/(nπ).
    fn modal_gain(&self, n: u32) -> f64 {
        4.0 / (f64::from(n) * PI) * (self.wavenumber(n) * self.depth).tanh()
    }

    /// The steady amplitude of the elevation at distance `s` from the left wall under sway
    /// x = A sin ωt, each odd mode damped with the ratio ζ:
    /// |Σₙ gₙ A cos(kₙs) ω²/(ωₙ² − ω² + 2iζωₙω)|, gₙ = 4 tanh(kₙD)/(nπ) (the undamped
    /// forced response of [`RectangularTank::sway_elevation`] when ζ = 0).
    pub fn sway_steady_amplitude(
        &self,
        s: f64,
        amplitude: f64,
        omega: f64,
        zeta: f64,
        odd_modes: u32,
    ) -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for j in 0..odd_modes {
            let n = 2 * j + 1;
            let k = self.wavenumber(n);
            let wn = self.natural_frequency(n);
            let c = self.modal_gain(n) * amplitude * (k * s).cos() * omega * omega;
            // c / (a + ib) = c (a − ib)/(a² + b²).
            let (a, b) = (wn * wn - omega * omega, 2.0 * zeta * wn * omega);
            let d = a * a + b * b;
            re += c * a / d;
            im -= c * b / d;
        }
        re.hypot(im)
    }

    /// Elevation ζ(s, t) (along the tank's axes, above the still level) for roll
    /// θ(t) = θ₀ sin ωt about a pivot on the tank's centre line `pivot_height` above the
    /// bottom, the fluid at rest in the tank at t = 0.
    ///
    /// With the absolute velocity potential split into the tank's rigid-body part (the
    /// Stokes–Joukowski potential of the rectangle) and the sloshing modes, each odd mode
    /// obeys β̈_n + ω_n² β_n = K_n [ẍ + gθ + θ̈ S_n], S_n = z_P + (2/k_n) tanh(k_n D/2), z_P
    /// the pivot's height above the still surface (Faltinsen & Timokha 2009, ch. 5, for
    /// the rectangle). A harmonic roll is so, mode by mode, a sway of amplitude
    /// A_n = θ₀ (S_n − g/ω²).
    pub fn roll_elevation(
        &self,
        s: f64,
        t: f64,
        theta: f64,
        omega: f64,
        pivot_height: f64,
        odd_modes: u32,
    ) -> f64 {
        let z_pivot = pivot_height - self.depth;
        let g = self.gravity;
        self.forced_elevation(s, t, omega, Start::RestInTank, odd_modes, |n| {
            let k = self.wavenumber(n);
            let s_n = z_pivot + 2.0 / k * (0.5 * k * self.depth).tanh();
            theta * (s_n - g / (omega * omega))
        })
    }

    /// Σ over the odd modes of the response to a modal forcing K_n ẍ_n with
    /// ẍ_n = −A_n ω² sin ωt, A_n = `equivalent_amplitude(n)`.
    fn forced_elevation(
        &self,
        s: f64,
        t: f64,
        omega: f64,
        start: Start,
        odd_modes: u32,
        equivalent_amplitude: impl Fn(u32) -> f64,
    ) -> f64 {
        (0..odd_modes)
            .map(|j| {
                let n = 2 * j + 1;
                let k = self.wavenumber(n);
                let wn = self.natural_frequency(n);
                self.modal_gain(n)
                    * equivalent_amplitude(n)
                    * modal_response(omega, wn, t, start)
                    * (k * s).cos()
            })
            .sum()
    }
}

/// β_n/(K_n A) for forcing at ω of a mode at ω_n, with the limit at resonance.
fn modal_response(w: f64, wn: f64, t: f64, start: Start) -> f64 {
    if (w - wn).abs() > 1e-9 * wn {
        let free = match start {
            Start::RestInTank => w / wn,
            Start::RestInInertialFrame => wn / w,
        };
        w * w / (w * w - wn * wn) * ((w * t).sin() - free * (wn * t).sin())
    } else {
        // d/dω of the bracket at ω = ω_n over d/dω (ω² − ω_n²) = 2ω_n, times ω_n².
        let derivative = match start {
            Start::RestInTank => t * (wn * t).cos() - (wn * t).sin() / wn,
            Start::RestInInertialFrame => t * (wn * t).cos() + (wn * t).sin() / wn,
        };
        0.5 * wn * derivative
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CASE1: RectangularTank = RectangularTank {
        length: 1.73,
        depth: 0.30,
        gravity: 9.81,
    };

    #[test]
    fn the_damped_steady_amplitude_is_the_forced_response_without_damping() {
        let (a, w, s) = (0.005, 2.0, 0.05);
        // Undamped, the forced part's amplitude: the RestInInertialFrame response minus
        // its free part, read at a crest of sin ωt.
        let undamped = CASE1.sway_steady_amplitude(s, a, w, 0.0, 50);
        let t = std::f64::consts::FRAC_PI_2 / w;
        let forced: f64 = (0..50)
            .map(|j| {
                let n = 2 * j + 1;
                let (k, wn) = (CASE1.wavenumber(n), CASE1.natural_frequency(n));
                CASE1.modal_gain(n) * a * w * w / (w * w - wn * wn) * (w * t).sin() * (k * s).cos()
            })
            .sum();
        assert!(
            (undamped - forced.abs()).abs() < 1e-12,
            "{undamped} {forced}"
        );
        // Damping bounds the resonance: at ω = ω₁ the first mode gives g₁A/(2ζ).
        let w1 = CASE1.natural_frequency(1);
        let at_resonance = CASE1.sway_steady_amplitude(0.0, a, w1, 0.02, 1);
        let g1 = 4.0 / PI * (PI / CASE1.length * CASE1.depth).tanh();
        assert!((at_resonance - g1 * a / 0.04).abs() < 1e-9 * at_resonance);
    }

    #[test]
    fn natural_frequencies_match_the_reference_table() {
        // linear-theory/linear_natural_frequencies_L1p73.csv, D = 0.30 and 0.50 m.
        assert!((CASE1.natural_frequency(1) - 2.974338).abs() < 1e-6);
        assert!((CASE1.natural_frequency(3) - 7.037392).abs() < 1e-6);
        let case2 = RectangularTank {
            depth: 0.50,
            ..CASE1
        };
        assert!((case2.natural_frequency(1) - 3.581793).abs() < 1e-6);
    }

    #[test]
    fn slow_forcing_tilts_the_surface_quasi_statically() {
        // As ω → 0 the surface is the tilted plane ζ = −ẍ_T x/g (up at the left wall while
        // the tank accelerates towards +x).
        let (a, w) = (0.002, 0.05);
        let t = 0.75 * 2.0 * PI / w; // sin ωt = −1: ẍ_T = +Aω²
        for s in [0.1, 0.5, 1.2] {
            let x = s - 0.5 * CASE1.length;
            let expected = -a * w * w * x / CASE1.gravity;
            let got = CASE1.sway_elevation(s, t, a, w, Start::RestInTank, 400);
            assert!(
                (got - expected).abs() < 0.02 * expected.abs(),
                "{s}: {got} {expected}"
            );
        }
    }

    #[test]
    fn slow_roll_tilts_the_surface_level_in_the_world() {
        // As ω → 0 the fluid stays level in the world: in the tank's axes ζ = −θ x, whatever
        // the pivot (the Euler term vanishes with ω²).
        let (theta0, w) = (0.002, 0.05);
        let t = 0.25 * 2.0 * PI / w; // θ = θ₀
        for pivot in [0.0, 0.3, 1.0] {
            for s in [0.1, 0.5, 1.2] {
                let x = s - 0.5 * CASE1.length;
                let expected = -theta0 * x;
                let got = CASE1.roll_elevation(s, t, theta0, w, pivot, 400);
                assert!(
                    (got - expected).abs() < 0.02 * expected.abs(),
                    "pivot {pivot}, s {s}: {got} {expected}"
                );
            }
        }
    }

    #[test]
    fn roll_about_a_raised_pivot_adds_the_sway_of_the_pivot_offset() {
        // Turning by θ about (0, z₀ + d) is turning about (0, z₀) and swaying by θ·d (to
        // first order): the responses differ by the sway response of amplitude θ₀ d.
        let (theta0, w, d) = (0.002, 3.1, 0.4);
        for t in [0.7, 2.9] {
            for s in [0.05, 0.6] {
                let low = CASE1.roll_elevation(s, t, theta0, w, 0.1, 400);
                let high = CASE1.roll_elevation(s, t, theta0, w, 0.1 + d, 400);
                let sway = CASE1.sway_elevation(s, t, theta0 * d, w, Start::RestInTank, 400);
                assert!((high - low - sway).abs() < 1e-12, "{t} {s}");
            }
        }
    }

    #[test]
    fn response_satisfies_the_modal_equation_and_starts_from_rest() {
        let (w, wn) = (3.488, CASE1.natural_frequency(1));
        let h = 1e-4;
        for start in [Start::RestInTank, Start::RestInInertialFrame] {
            let b = |t: f64| modal_response(w, wn, t, start);
            for t in [0.3, 1.7, 4.2] {
                let acc = (b(t + h) - 2.0 * b(t) + b(t - h)) / (h * h);
                // β̈ + ω_n² β = ẍ_T/A = −ω² sin ωt
                let residual = acc + wn * wn * b(t) + w * w * (w * t).sin();
                assert!(residual.abs() < 1e-4, "{start:?} {t}: {residual}");
            }
            assert_eq!(b(0.0), 0.0);
            let slope = (b(h) - b(0.0)) / h;
            let expected = match start {
                Start::RestInTank => 0.0,
                // Impulsive start: the fluid lags the tank by Aω.
                Start::RestInInertialFrame => w * w / (w * w - wn * wn) * (w - wn * wn / w),
            };
            assert!((slope - expected).abs() < 1e-3, "{start:?}: {slope}");
        }
    }

    #[test]
    fn resonance_is_the_limit_of_nearby_frequencies() {
        let wn = CASE1.natural_frequency(1);
        for t in [0.5, 3.0, 9.0] {
            let at = modal_response(wn, wn, t, Start::RestInTank);
            let near = modal_response(wn * (1.0 + 1e-6), wn, t, Start::RestInTank);
            assert!(
                (at - near).abs() < 1e-4 * (1.0 + at.abs()),
                "{t}: {at} {near}"
            );
        }
    }
}
