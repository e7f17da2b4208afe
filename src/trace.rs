//! The trace of a run: what the vehicle's sensors read at each output
//! sample, and the wheel forces applied over the step that follows. The
//! physics writes it; the analysis and the reports read it. A measured log
//! enters the analysis in the same form.

/// Kinematic readings of one vehicle at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kinematics {
    /// Rear-axle midpoint x (m).
    pub x_m: f64,
    /// Rear-axle midpoint y (m).
    pub y_m: f64,
    /// Rear-body heading θ (rad).
    pub theta_rad: f64,
    /// Front-body heading θ₁ (rad; = θ for AS and ES).
    pub theta1_rad: f64,
    /// Front-axle midpoint x (m).
    pub front_x_m: f64,
    /// Front-axle midpoint y (m).
    pub front_y_m: f64,
    /// V, speed of the rear-axle midpoint (m/s).
    pub v_mps: f64,
    /// Rear-axle-midpoint velocity along the rear wheel direction (m/s; negative reversing).
    pub v_along_mps: f64,
    /// γ (rad).
    pub gamma_rad: f64,
    /// γ̇ (rad/s).
    pub gamma_rate_radps: f64,
    /// α (rad).
    pub alpha_rad: f64,
    /// β (rad).
    pub beta_rad: f64,
    /// θ̇ (rad/s).
    pub yaw_rate_radps: f64,
}

/// What one wheel did over one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelSample {
    /// Wheel slip angle, paper convention: wheel direction − contact-point velocity direction (rad).
    pub slip_rad: f64,
    /// Normal load (N).
    pub fz_n: f64,
    /// μ under the contact point.
    pub mu: f64,
    /// Index of the patch under the wheel (`None`: default ground).
    pub patch: Option<usize>,
    /// Lateral force in the wheel frame, positive to the wheel's left (N).
    pub fy_n: f64,
    /// Longitudinal force in the wheel frame (N).
    pub fx_n: f64,
    /// Steer angle of the wheel relative to its body (rad).
    pub steer_rad: f64,
    /// Slip ratio κ = (ωr − v_long)/max(|v_long|, v_min) at the end of the
    /// step; 0 without wheel spin (the wheel is taken to roll without slip).
    pub kappa: f64,
    /// Wheel speed ω at the end of the step (rad/s); `None` without wheel spin.
    pub omega_radps: Option<f64>,
    /// Drive torque the driveline puts on the wheel over the step, brake
    /// torque excluded (N·m); `None` without wheel spin.
    pub torque_nm: Option<f64>,
}

/// The state at time `t_s` and the forces applied over the step that follows.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// The paper's kinematic quantities.
    pub kin: Kinematics,
    /// Lateral acceleration of the vehicle's CG, normal to its velocity, positive left (m/s²).
    pub lat_accel_mps2: f64,
    /// Commanded drive force of the whole vehicle (N).
    pub drive_force_n: f64,
    /// Target speed (m/s).
    pub target_speed_mps: f64,
    /// fl, fr, rl, rr.
    pub wheels: [WheelSample; 4],
}

/// The samples of a run, one per output interval, the first at t = 0 and the
/// last at the end of the run.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Samples in time order.
    pub samples: Vec<Sample>,
    /// Names of the terrain patches, for the `patch` index of a wheel sample.
    pub patch_names: Vec<String>,
}
