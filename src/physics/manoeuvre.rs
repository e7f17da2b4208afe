//! Standard transient manoeuvres as driver inputs: a thin named layer over
//! the steering time profile ([`super::driver::SteeringSpec::Profile`]) and
//! the pure-pursuit path follower, so that no manoeuvre adds integration of
//! its own.
//!
//! * **Step steer**, ISO 7401:2011 §8.2 (lateral transient response, step
//!   input): from straight running, the steering angle ramps at a stated
//!   rate to its amplitude at t₀ and is held. The standard asks for a ramp
//!   of at most 0.15 s (10 %–90 %) to a steady lateral acceleration of
//!   4 m/s²; the vehicle's own `steering_rate_degps` still limits the
//!   actuator, as the standard's steering robot is limited.
//! * **Sine steer**, ISO 7401:2011 §8.4 (continuous sinusoidal input; one
//!   period is the §8.3 "single sine"): γ = A sin(2π f (t − t₀)) for a whole
//!   number of periods or fraction of one, then 0.
//! * **Double lane change**, ISO 3888-1:2018: a closed-loop track of five
//!   sections of 15, 30, 25, 25 and 15 m; lanes 1, 3 and 5 are coned with
//!   widths 1.1 w + 0.25, 1.2 w + 0.25 and 1.3 w + 0.25 m (w the vehicle
//!   width), lane 3 offset sideways by 3.5 m. [`DoubleLaneChange`] gives the
//!   cones' lanes and a centre line for the pure-pursuit follower.
//! * **Articulation swing** (for RS): the frames swung at constant
//!   articulation rate between ±A, at walking pace. The model's γ̇ term
//!   l₁ γ̇ in eq. (3)/(4) is then comparable to V sin γ; a model without it
//!   needs an apparent slip α − β ≈ atan(l₁ γ̇ / V).

/// Points per period of a sampled sine: the chord between samples 5° apart
/// in phase departs from the sine by at most A (1 − cos 2.5°) = 9.5e-4 A.
pub const SINE_POINTS_PER_PERIOD: usize = 72;

/// ISO 7401 step steer: (t, γ) points of a ramp from 0 at `start_s` (s) at
/// `rate_radps` (rad/s, > 0) to `amplitude_rad` (rad, signed), held after.
pub fn step_steer(amplitude_rad: f64, rate_radps: f64, start_s: f64) -> Vec<(f64, f64)> {
    let ramp_s = amplitude_rad.abs() / rate_radps;
    let mut p = vec![(0.0, 0.0)];
    if start_s > 0.0 {
        p.push((start_s, 0.0));
    }
    if ramp_s > 0.0 {
        p.push((start_s + ramp_s, amplitude_rad));
    } else {
        p[0].1 = amplitude_rad;
    }
    p
}

/// ISO 7401 sine steer: γ = A sin(2π f (t − t₀)) for `periods` periods
/// from `start_s` (s), 0 before and after; `amplitude_rad` (rad, signed),
/// `frequency_hz` (> 0), `periods` (> 0, a fraction ends mid-period and
/// holds the angle reached), sampled at [`SINE_POINTS_PER_PERIOD`].
pub fn sine_steer(
    amplitude_rad: f64,
    frequency_hz: f64,
    periods: f64,
    start_s: f64,
) -> Vec<(f64, f64)> {
    let n = ((periods * SINE_POINTS_PER_PERIOD as f64).ceil() as usize).max(1);
    let mut p = vec![(0.0, 0.0)];
    if start_s > 0.0 {
        p.push((start_s, 0.0));
    }
    for i in 1..=n {
        let cycles = (i as f64 / SINE_POINTS_PER_PERIOD as f64).min(periods);
        let phase = std::f64::consts::TAU * cycles;
        p.push((start_s + cycles / frequency_hz, amplitude_rad * phase.sin()));
    }
    p
}

/// Articulation swing: γ from 0 at `start_s` (s) to +A, then `swings`
/// sweeps between ±A at the constant rate `rate_radps` (rad/s, > 0), held
/// at the last end; A = `amplitude_rad` (rad, signed).
pub fn swing(amplitude_rad: f64, rate_radps: f64, start_s: f64, swings: u32) -> Vec<(f64, f64)> {
    let half_s = amplitude_rad.abs() / rate_radps;
    let mut p = vec![(0.0, 0.0)];
    if start_s > 0.0 {
        p.push((start_s, 0.0));
    }
    let mut t = start_s + half_s;
    p.push((t, amplitude_rad));
    for i in 0..swings {
        t += 2.0 * half_s;
        let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
        p.push((t, sign * amplitude_rad));
    }
    p
}

/// ISO 3888-1 section lengths (m): entry lane, lane change, offset lane,
/// lane change back, exit lane.
pub const DLC_SECTIONS_M: [f64; 5] = [15.0, 30.0, 25.0, 25.0, 15.0];
/// ISO 3888-1 lateral offset of lane 3 (m), between the lanes' right-hand
/// cone lines (the side the vehicle leaves from); the centre lines are then
/// 3.5 m + (width₃ − width₁)/2 apart.
pub const DLC_OFFSET_M: f64 = 3.5;

/// The ISO 3888-1 double lane change laid along +x from (x₀, y₀) (the
/// start of section 1, on its centre line) for a vehicle `vehicle_width_m`
/// wide, turning left into lane 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubleLaneChange {
    /// Start of section 1 on its centre line (m).
    pub x0_m: f64,
    /// See `x0_m`.
    pub y0_m: f64,
    /// Vehicle width w (m).
    pub vehicle_width_m: f64,
}

impl DoubleLaneChange {
    /// Widths of lanes 1, 3 and 5 (m): 1.1 w + 0.25, 1.2 w + 0.25, 1.3 w + 0.25.
    pub fn lane_widths_m(&self) -> [f64; 3] {
        let w = self.vehicle_width_m;
        [1.1 * w + 0.25, 1.2 * w + 0.25, 1.3 * w + 0.25]
    }

    /// Lateral offset of lane 3's centre line from lane 1's (m).
    pub fn centre_offset_m(&self) -> f64 {
        let [w1, w3, _] = self.lane_widths_m();
        DLC_OFFSET_M + (w3 - w1) / 2.0
    }

    /// The coned lanes: (x_start, x_end, y_centre, width), in metres.
    pub fn lanes(&self) -> [(f64, f64, f64, f64); 3] {
        let [w1, w3, w5] = self.lane_widths_m();
        let x = self.section_starts_m();
        let (y, dy) = (self.y0_m, self.centre_offset_m());
        [
            (x[0], x[1], y, w1),
            (x[2], x[3], y + dy, w3),
            (x[4], x[5], y, w5),
        ]
    }

    /// x at the start of each section and at the end of the last (m).
    pub fn section_starts_m(&self) -> [f64; 6] {
        let mut x = [self.x0_m; 6];
        for i in 0..5 {
            x[i + 1] = x[i] + DLC_SECTIONS_M[i];
        }
        x
    }

    /// The centre line as a polyline every `step_m` (m), with `run_in_m`
    /// (m) of straight before section 1 and `run_out_m` (m) beyond section
    /// 5 (pure pursuit steers for the path's end once past it): straight in lanes 1, 3 and 5, and
    /// across each change a half-cosine, y = y₀ + Δ (1 − cos(π s/ℓ))/2,
    /// whose curvature is largest at the section's ends (π² Δ / 2ℓ²:
    /// 0.021 1/m over the 30 m change for Δ = 3.6 m). The standard fixes the
    /// cones, not the line; this is the smooth line through the lanes'
    /// centres that a path follower can track.
    pub fn centre_line(&self, step_m: f64, run_in_m: f64, run_out_m: f64) -> Vec<(f64, f64)> {
        let x = self.section_starts_m();
        let (start, end) = (x[0] - run_in_m, x[5] + run_out_m);
        let n = ((end - start) / step_m).ceil() as usize;
        (0..=n)
            .map(|i| {
                let xi = (start + i as f64 * step_m).min(end);
                (xi, self.centre_y_m(xi))
            })
            .collect()
    }

    /// y of the centre line at `x` (m).
    pub fn centre_y_m(&self, x_m: f64) -> f64 {
        let x = self.section_starts_m();
        let dy = self.centre_offset_m();
        let blend = |a: f64, b: f64| {
            let s = ((x_m - a) / (b - a)).clamp(0.0, 1.0);
            (1.0 - (std::f64::consts::PI * s).cos()) / 2.0
        };
        let up = blend(x[1], x[2]);
        let down = blend(x[3], x[4]);
        self.y0_m + dy * (up - down)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ramp reaches the amplitude after amplitude/rate and holds it: a
    /// 6° step at 40°/s from t₀ = 1 s ends at 1.15 s (exact arithmetic).
    #[test]
    fn step_steer_ramps_at_its_rate_and_holds() {
        let p = step_steer(6f64.to_radians(), 40f64.to_radians(), 1.0);
        assert_eq!(p.len(), 3);
        assert_eq!(p[1], (1.0, 0.0));
        assert!((p[2].0 - 1.15).abs() < 1e-12 && (p[2].1 - 6f64.to_radians()).abs() < 1e-15);
        assert_eq!(crate::physics::driver::interpolate(&p, 9.0), p[2].1);
    }

    /// The sampled sine is within its stated chord error 9.5e-4 A of
    /// A sin(2π f t) everywhere (checked on a fine grid; measured 9.5e-4),
    /// and is 0 again after one period.
    #[test]
    fn sine_steer_follows_the_sine_within_its_chord_error() {
        let (a, f) = (0.1, 0.5);
        let p = sine_steer(a, f, 1.0, 2.0);
        let mut worst: f64 = 0.0;
        for i in 0..=4000 {
            let t = 2.0 + i as f64 * 0.0005;
            let exact = a * (std::f64::consts::TAU * f * (t - 2.0)).sin();
            worst = worst.max((crate::physics::driver::interpolate(&p, t) - exact).abs());
        }
        assert!(worst <= 9.6e-4 * a, "{worst}");
        assert!(crate::physics::driver::interpolate(&p, 10.0).abs() < 1e-15);
    }

    /// Swings between ±A at the stated rate: every segment after the first
    /// lasts 2A/rate.
    #[test]
    fn swing_alternates_at_constant_rate() {
        let p = swing(0.2, 0.1, 0.0, 3);
        let rates: Vec<f64> = p
            .windows(2)
            .map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
            .collect();
        assert_eq!(rates.len(), 4);
        for (i, r) in rates.iter().enumerate() {
            let expected = if i % 2 == 0 { 0.1 } else { -0.1 };
            assert!((r - expected).abs() < 1e-12, "{i}: {r}");
        }
    }

    /// The centre line lies on every lane's centre over the lane's whole
    /// length, so it clears the cones by (width − w)/2 on each side; the
    /// lanes follow the standard's 15/30/25/25/15 m.
    #[test]
    fn lane_change_centre_line_runs_down_the_lanes() {
        let d = DoubleLaneChange {
            x0_m: 10.0,
            y0_m: -2.0,
            vehicle_width_m: 1.8,
        };
        assert_eq!(d.section_starts_m(), [10.0, 25.0, 55.0, 80.0, 105.0, 120.0]);
        for (x0, x1, y, _) in d.lanes() {
            for i in 0..=10 {
                let x = x0 + (x1 - x0) * i as f64 / 10.0;
                assert!((d.centre_y_m(x) - y).abs() < 1e-12, "{x}");
            }
        }
        assert!((d.centre_offset_m() - (3.5 + 0.05 * 1.8)).abs() < 1e-12);
        let line = d.centre_line(0.5, 5.0, 20.0);
        assert_eq!((line[0].0, line.last().unwrap().0), (5.0, 140.0));
    }
}
