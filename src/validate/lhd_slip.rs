//! lhd_slip.md: where the LHD's k_α = 66.19 %, k_β = 16.62 % (Scheding et
//! al. 1999, the paper's only measured input) could come from. The loader
//! of `scenarios/mine_turn.ron` carries the sensors and the EKF of
//! [`crate::estimate`]; each candidate effect is applied alone (or in
//! combination) at physically plausible sizes, and the k̂ the filter reports
//! is set against the emergent k of the same run.
//!
//! Physical candidates change the simulated machine (a new physics run);
//! sensor, model and tuning candidates change only the estimator and reuse
//! the physics run of their operating point.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

use super::paper::laps::quantiles;
use super::template::Fill;
use super::{placeholders, Report, Size};
use crate::error::IoContext;
use crate::estimate::{EstimateSummary, Estimator};
use crate::format::{csv_text, fixed, fixed_opt, md_table};
use crate::kinematics::Geometry;
use crate::physics::driver::SpeedSpec;
use crate::physics::terrain::PatchShape;
use crate::physics::vehicle::BodySpec;
use crate::physics::wheel_spin::Differential;
use crate::pipeline::{analyse_trace, run_estimator, simulate};
use crate::scenario::file::{EstimatorFile, GyroFile, PatchFile, RoughFloorFile, WheelsFile};
use crate::scenario::{Scenario, ScenarioFile, SteeringFile};
use crate::Result;

/// The measured LHD percentages the paper takes from Scheding et al.
pub const TARGET: (f64, f64) = (0.6619, 0.1662);

/// A physics variant: a name and its edit of mine_turn.ron's file.
struct Physics {
    name: &'static str,
    what: &'static str,
    /// The edit; an error names what mine_turn.ron lacks for it.
    edit: fn(&mut ScenarioFile) -> Result<()>,
}

/// Sets the target speed (m/s).
fn speed(f: &mut ScenarioFile, v_mps: f64) {
    f.driver.speed = SpeedSpec::Constant(v_mps);
}

/// Sets the steering command to a turn of radius `r_m` (m).
fn radius(f: &mut ScenarioFile, r_m: f64) {
    f.driver.steering = SteeringFile::Radius(r_m);
}

/// An articulated geometry of l₁ (front axle to hinge) and l₂ (hinge to
/// rear axle), in m.
const fn articulated(l1_m: f64, l2_m: f64) -> Geometry {
    Geometry::Articulated { l1_m, l2_m }
}

/// What mine_turn.ron lacks for an edit, as the report's error.
fn lacks(what: &str) -> crate::Error {
    crate::Error::BadInput(format!("mine_turn.ron has no {what}"))
}

/// What the variants' descriptions say of the base machine (`what`: 4 m/s
/// on R = 15 m over wet concrete of μ 0.55, a 26 t front frame, l₁ = l₂ =
/// 1.8 m, a 5e6 N·m/rad articulation): an error naming the first that
/// mine_turn.ron no longer holds, so that an edited base cannot leave a
/// description silently wrong.
fn premises(f: &ScenarioFile) -> Result<()> {
    let v = &f.vehicle;
    let checks = [
        (
            "speed Constant(4.0)",
            matches!(f.driver.speed, SpeedSpec::Constant(x) if x == 4.0),
        ),
        (
            "steering Radius(15.0)",
            matches!(f.driver.steering, SteeringFile::Radius(r) if r == 15.0),
        ),
        ("terrain.default_mu 0.55", f.terrain.default_mu == 0.55),
        (
            "geometry Articulated(l1_m: 1.8, l2_m: 1.8)",
            matches!(v.geometry, Geometry::Articulated { l1_m, l2_m } if l1_m == 1.8 && l2_m == 1.8),
        ),
        (
            "front_frame of 26000 kg",
            v.front_frame.as_ref().is_some_and(|b| b.mass_kg == 26000.0),
        ),
        (
            "articulation stiffness 5.0e6 N·m/rad",
            v.articulation.stiffness_nm_per_rad == 5.0e6,
        ),
    ];
    match checks.iter().find(|(_, holds)| !holds) {
        Some((what, _)) => Err(lacks(&format!(
            "{what}, which lhd_slip's variants describe"
        ))),
        None => Ok(()),
    }
}

/// Removes mine_turn.ron's first patch named `name`; an error if it has
/// none (a renamed patch would otherwise stay on the ground unnoticed).
fn remove_patch(f: &mut ScenarioFile, name: &str) -> Result<()> {
    let patches = &mut f.terrain.patches;
    let i = patches
        .iter()
        .position(|p| p.name == name)
        .ok_or_else(|| lacks(&format!("patch named {name:?}")))?;
    patches.remove(i);
    Ok(())
}

/// Tramming: a 70 m radius (γ ≈ 3°, the articulation of driving along a
/// drift) at 4 m/s on uniform wet concrete.
fn tram(f: &mut ScenarioFile) -> Result<()> {
    radius(f, 70.0);
    remove_patch(f, "gravel")?;
    remove_patch(f, "mud")
}

/// Rotating 17.5R25 wheels (r = 0.67 m, I = 70 kg·m², C_κ = 1.5 MN) with
/// `differential` on both axles.
fn wheels(f: &mut ScenarioFile, differential: Differential) {
    let mut w = WheelsFile::new(70.0, 0.67, 1.5e6);
    w.differential = differential;
    f.vehicle.wheels = Some(w);
}

/// The mirrored machine: front and rear frames swapped with their tyres,
/// so that it drives forward as the loader reverses; an error if the
/// loader has not both frames (a swap of nothing would change nothing).
fn mirror(f: &mut ScenarioFile) -> Result<()> {
    let v = &mut f.vehicle;
    if v.front_frame.is_none() || v.rear_frame.is_none() {
        return Err(lacks("front and rear frame to mirror"));
    }
    std::mem::swap(&mut v.front_frame, &mut v.rear_frame);
    std::mem::swap(&mut v.front_tyre, &mut v.rear_tyre);
    Ok(())
}

/// The physics variants; the first is the base.
const PHYSICS: &[Physics] = &[
    Physics {
        name: "base",
        what: "mine_turn as committed: 4 m/s, R = 15 m, full bucket",
        edit: |_| Ok(()),
    },
    Physics {
        name: "v2",
        what: "2 m/s",
        edit: |f| {
            speed(f, 2.0);
            Ok(())
        },
    },
    Physics {
        name: "v1",
        what: "1 m/s (walking pace)",
        edit: |f| {
            speed(f, 1.0);
            Ok(())
        },
    },
    Physics {
        name: "v0.5",
        what: "0.5 m/s",
        edit: |f| {
            speed(f, 0.5);
            Ok(())
        },
    },
    Physics {
        name: "r8",
        what: "R = 8 m at 3 m/s",
        edit: |f| {
            speed(f, 3.0);
            radius(f, 8.0);
            Ok(())
        },
    },
    Physics {
        name: "swing",
        what: "1 m/s, articulation swung ±20° (12°/s) about the 15 m turn's angle",
        edit: |f| {
            speed(f, 1.0);
            f.driver.steering = SteeringFile::ProfileDeg(vec![
                (0.0, 14.0),
                (10.0, 14.0),
                (15.0, 34.0),
                (20.0, 14.0),
                (25.0, -6.0),
                (30.0, 14.0),
                (35.0, 34.0),
                (40.0, 14.0),
                (45.0, -6.0),
                (50.0, 14.0),
                (55.0, 34.0),
                (60.0, 14.0),
            ]);
            Ok(())
        },
    },
    Physics {
        name: "relaxation",
        what: "tyre relaxation length 1.0 m, both axles",
        edit: |f| {
            *f.vehicle.front_tyre.relaxation_length_m_mut() = 1.0;
            *f.vehicle.rear_tyre.relaxation_length_m_mut() = 1.0;
            Ok(())
        },
    },
    Physics {
        name: "compliance",
        what: "articulation 10× softer (5e5 N·m/rad): frame compliance",
        edit: |f| {
            f.vehicle.articulation.stiffness_nm_per_rad = 5.0e5;
            Ok(())
        },
    },
    Physics {
        name: "rough",
        what: "rough floor: μ and load ±20 % (1σ), ℓ = 2 m",
        edit: |f| {
            let mut r = RoughFloorFile::new(2.0);
            r.seed = 3;
            r.mu_relative_std = 0.2;
            r.load_relative_std = 0.2;
            f.terrain.rough_floor = Some(r);
            Ok(())
        },
    },
    Physics {
        name: "slope",
        what: "the whole floor on a 5° grade with 3° cross-slope",
        // First in the list: mine_turn.ron's own patches win where they lie.
        edit: |f| {
            let slope = PatchFile {
                name: "slope".into(),
                mu: 0.55,
                x_m: 0.0,
                y_m: 0.0,
                angle_deg: 0.0,
                shape: PatchShape::Rectangle {
                    width_m: 200.0,
                    height_m: 200.0,
                },
                grade_deg: 5.0,
                cross_slope_deg: 3.0,
                rolling_resistance: None,
            };
            f.terrain.patches.insert(0, slope);
            Ok(())
        },
    },
    Physics {
        name: "tram",
        what: "tramming: R = 70 m (γ ≈ 3°) at 4 m/s on uniform wet concrete",
        edit: tram,
    },
    Physics {
        name: "tram_open",
        what: "tramming with rotating wheels (17.5R25: r = 0.67 m, I = 70 kg·m², C_κ = 1.5 MN), open differentials",
        edit: |f| {
            tram(f)?;
            wheels(f, Differential::Open);
            Ok(())
        },
    },
    Physics {
        name: "tram_locked",
        what: "tramming with rotating wheels, both axles' differentials locked",
        edit: |f| {
            tram(f)?;
            wheels(f, Differential::Locked);
            Ok(())
        },
    },
    Physics {
        name: "tram_reverse",
        what: "tramming in reverse at 4 m/s, as the mirrored machine driving forward: bucket frame and its tyres trailing",
        edit: |f| {
            tram(f)?;
            mirror(f)
        },
    },
    Physics {
        name: "tram_reverse_locked",
        what: "tramming in reverse (the mirrored machine) with both differentials locked",
        edit: |f| {
            tram(f)?;
            mirror(f)?;
            wheels(f, Differential::Locked);
            Ok(())
        },
    },
    Physics {
        name: "tram_front_short",
        what: "tramming with unequal frames: l₁ = 1.4 m, l₂ = 2.2 m (hinge nearer the front axle)",
        edit: |f| {
            tram(f)?;
            f.vehicle.geometry = articulated(1.4, 2.2);
            Ok(())
        },
    },
    Physics {
        name: "tram_front_long",
        what: "tramming with unequal frames: l₁ = 2.2 m, l₂ = 1.4 m (hinge nearer the rear axle)",
        edit: |f| {
            tram(f)?;
            f.vehicle.geometry = articulated(2.2, 1.4);
            Ok(())
        },
    },
    Physics {
        name: "empty",
        what: "empty bucket: front frame 26 t → 18 t",
        edit: |f| {
            let frame = f
                .vehicle
                .front_frame
                .as_mut()
                .ok_or_else(|| lacks("front frame to empty"))?;
            *frame = BodySpec {
                mass_kg: 18000.0,
                yaw_inertia_kgm2: 48000.0,
                cg_from_axle_m: 0.5,
            };
            Ok(())
        },
    },
];

/// An estimator case: its group, name, physics variant, its edit of the
/// default sensors and filter, and a bias added to the heading of every
/// pose fix (deg).
struct Case {
    group: &'static str,
    name: &'static str,
    physics: &'static str,
    estimator: fn(&mut EstimatorFile),
    heading_bias_deg: f64,
}

const fn case(
    group: &'static str,
    name: &'static str,
    physics: &'static str,
    estimator: fn(&mut EstimatorFile),
) -> Case {
    Case {
        group,
        name,
        physics,
        estimator,
        heading_bias_deg: 0.0,
    }
}

/// A tramming case with heading bias `b` (deg) on its fixes.
const fn biased(name: &'static str, estimator: fn(&mut EstimatorFile), b: f64) -> Case {
    Case {
        group: "tramming",
        name,
        physics: "tram",
        estimator,
        heading_bias_deg: b,
    }
}

/// Every case of the full report; the quick report keeps those marked in [`QUICK`].
const CASES: &[Case] = &[
    case("baseline", "noise only", "base", |_| {}),
    case("articulation sensor", "offset 0.5°", "base", |e| {
        e.steering.offset_deg = 0.5
    }),
    case("articulation sensor", "offset 1°", "base", |e| {
        e.steering.offset_deg = 1.0
    }),
    case("articulation sensor", "offset 2°", "base", |e| {
        e.steering.offset_deg = 2.0
    }),
    case("articulation sensor", "gain −10 %", "base", |e| {
        e.steering.gain_error = -0.1
    }),
    case("articulation sensor", "gain +10 %", "base", |e| {
        e.steering.gain_error = 0.1
    }),
    case("articulation sensor", "quantised 1°", "base", |e| {
        e.steering.resolution_deg = 1.0
    }),
    case("odometry", "scale −5 %", "base", |e| {
        e.odometry.scale_error = -0.05
    }),
    case("odometry", "scale +5 %", "base", |e| {
        e.odometry.scale_error = 0.05
    }),
    case(
        "hinge position",
        "model l₁/l₂ = 1.5/2.1 m",
        "base",
        |e| e.model_geometry = Some(articulated(1.5, 2.1)),
    ),
    case(
        "hinge position",
        "model l₁/l₂ = 2.1/1.5 m",
        "base",
        |e| e.model_geometry = Some(articulated(2.1, 1.5)),
    ),
    case(
        "fix reference point",
        "fix 1 m behind the rear axle",
        "base",
        |e| e.pose_fix.offset_m = -1.0,
    ),
    case(
        "fix reference point",
        "fix 2.4 m behind the rear axle",
        "base",
        |e| e.pose_fix.offset_m = -2.4,
    ),
    case(
        "fix reference point",
        "fix at the hinge (1.8 m ahead)",
        "base",
        |e| e.pose_fix.offset_m = 1.8,
    ),
    case("fix timing", "latency 0.3 s", "base", |e| {
        e.pose_fix.latency_s = 0.3
    }),
    case("tuning", "q_s 0.01°/√s (ratio 0.14)", "base", |e| {
        e.tuning.slip_walk_degps = 0.01
    }),
    case("tuning", "q_s 0.03°/√s (ratio 0.43)", "base", |e| {
        e.tuning.slip_walk_degps = 0.03
    }),
    case("tuning", "q_s 0.2°/√s (ratio 2.9)", "base", |e| {
        e.tuning.slip_walk_degps = 0.2
    }),
    case("tuning", "q_s 0.7°/√s (ratio 10)", "base", |e| {
        e.tuning.slip_walk_degps = 0.7
    }),
    case("tuning", "q_s 7°/√s (ratio 100)", "base", |e| {
        e.tuning.slip_walk_degps = 7.0
    }),
    case("tuning", "gyro 0.05°/s added", "base", |e| {
        e.gyro = Some(GyroFile {
            sigma_degps: 0.05,
            bias_degps: 0.0,
        })
    }),
    case("speed", "2 m/s", "v2", |_| {}),
    case("speed", "1 m/s", "v1", |_| {}),
    case("speed", "0.5 m/s", "v0.5", |_| {}),
    case(
        "low-speed articulation",
        "1 m/s, frames swinging ±20°",
        "swing",
        |_| {},
    ),
    case(
        "low-speed articulation",
        "1 m/s, swinging, latency 0.3 s",
        "swing",
        |e| e.pose_fix.latency_s = 0.3,
    ),
    case("tyre relaxation", "σ = 1 m", "relaxation", |_| {}),
    case(
        "frame compliance",
        "articulation 10× softer",
        "compliance",
        |_| {},
    ),
    case("floor", "rough ±20 %", "rough", |_| {}),
    case("floor", "5° grade, 3° cross-slope", "slope", |_| {}),
    case("load", "empty bucket", "empty", |_| {}),
    case("combined", "1 m/s, offset 1°", "v1", |e| {
        e.steering.offset_deg = 1.0
    }),
    case("combined", "1 m/s, fix 2.4 m behind", "v1", |e| {
        e.pose_fix.offset_m = -2.4
    }),
    case(
        "combined",
        "1 m/s, fix 2.4 m behind, offset 1°",
        "v1",
        |e| {
            e.pose_fix.offset_m = -2.4;
            e.steering.offset_deg = 1.0;
        },
    ),
    case(
        "combined",
        "4 m/s, fix 2.4 m behind, gain +10 %",
        "base",
        |e| {
            e.pose_fix.offset_m = -2.4;
            e.steering.gain_error = 0.1;
        },
    ),
    case(
        "combined",
        "4 m/s, fix 1.3 m behind, gain −33 %",
        "base",
        |e| {
            e.pose_fix.offset_m = -1.3;
            e.steering.gain_error = -0.33;
        },
    ),
    case(
        "combined",
        "4 m/s, fix 2.0 m behind, model l₁ = l₂ = 2.7 m",
        "base",
        |e| {
            e.pose_fix.offset_m = -2.0;
            e.model_geometry = Some(articulated(2.7, 2.7));
        },
    ),
    case(
        "combined",
        "1 m/s, fix 2.3 m behind, model l₁ = l₂ = 2.7 m",
        "v1",
        |e| {
            e.pose_fix.offset_m = -2.3;
            e.model_geometry = Some(articulated(2.7, 2.7));
        },
    ),
    case(
        "combined",
        "4 m/s, fix 0.5 m behind, odometry −33 %",
        "base",
        |e| {
            e.pose_fix.offset_m = -0.5;
            e.odometry.scale_error = -0.33;
        },
    ),
    case(
        "fix reference point",
        "fix 2.4 m behind, R = 8 m",
        "r8",
        |e| e.pose_fix.offset_m = -2.4,
    ),
    case(
        "model length",
        "model l₁ = l₂ = 2.7 m (1.5×)",
        "base",
        |e| e.model_geometry = Some(articulated(2.7, 2.7)),
    ),
    case("tramming", "tramming, noise only", "tram", |_| {}),
    case("tramming", "tramming, offset −1°", "tram", |e| {
        e.steering.offset_deg = -1.0
    }),
    case("tramming", "tramming, offset −1.5°", "tram", |e| {
        e.steering.offset_deg = -1.5
    }),
    case("tramming", "tramming, offset −2°", "tram", |e| {
        e.steering.offset_deg = -2.0
    }),
    case("tramming", "tramming, offset +1.5°", "tram", |e| {
        e.steering.offset_deg = 1.5
    }),
    case("tramming", "tramming, offset +2°", "tram", |e| {
        e.steering.offset_deg = 2.0
    }),
    biased("tramming, heading bias 1°", |_| {}, 1.0),
    biased("tramming, heading bias 2°", |_| {}, 2.0),
    biased(
        "tramming, offset −1°, heading bias 1.1°",
        |e| e.steering.offset_deg = -1.0,
        1.1,
    ),
    case(
        "tramming",
        "tramming, wheels, open differentials",
        "tram_open",
        |_| {},
    ),
    case(
        "tramming",
        "tramming, wheels, locked differentials",
        "tram_locked",
        |_| {},
    ),
    case("tramming", "tramming in reverse", "tram_reverse", |_| {}),
    case(
        "tramming",
        "tramming in reverse, locked differentials",
        "tram_reverse_locked",
        |_| {},
    ),
    case(
        "tramming",
        "tramming, l₁/l₂ = 1.4/2.2 m",
        "tram_front_short",
        |_| {},
    ),
    case(
        "tramming",
        "tramming, l₁/l₂ = 2.2/1.4 m",
        "tram_front_long",
        |_| {},
    ),
];

/// The cases of the quick report (the anchors of keys.csv).
const QUICK: &[&str] = &["noise only", "offset 1°", "fix 2.4 m behind the rear axle"];

/// Sensor-noise seeds of each case's ensemble (the same in the quick
/// report, whose anchor cases are keys).
pub const SEEDS: u64 = 16;

/// One row of the report: a case and its seeded ensemble.
struct Row {
    group: &'static str,
    name: &'static str,
    what: String,
    k_alpha: f64,
    k_beta: f64,
    /// Steady mean articulation angle of the physics run (deg).
    gamma_deg: f64,
    /// The estimator's summary for seeds 1 ..= [`SEEDS`].
    est: Vec<EstimateSummary>,
}

/// (5 %, median, 95 %) of a summary figure over the seeds that did not diverge.
type Spread = (f64, f64, f64);

impl Row {
    fn spread(&self, f: impl Fn(&EstimateSummary) -> Option<f64>) -> Option<Spread> {
        let v: Vec<f64> = self.est.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| quantiles(&v))
    }
    fn k_alpha(&self) -> Option<Spread> {
        self.spread(|e| e.k_alpha)
    }
    fn k_beta(&self) -> Option<Spread> {
        self.spread(|e| e.k_beta)
    }
    fn diverged(&self) -> usize {
        self.est
            .iter()
            .filter(|e| e.diverged_at_s.is_some())
            .count()
    }
}

/// mine_turn.ron's file `base` with physics variant `p`'s edit and, if
/// given, the `estimator` section, checked.
fn variant(base: &ScenarioFile, p: &Physics, estimator: Option<EstimatorFile>) -> Result<Scenario> {
    let mut f = base.clone();
    (p.edit)(&mut f).map_err(|e| e.context(format!("lhd_slip: variant {}", p.name)))?;
    if estimator.is_some() {
        f.estimator = estimator;
    }
    Ok(Scenario::from_file(f)?)
}

/// Builds the report from `scenarios_dir/mine_turn.ron`.
pub fn report(scenarios_dir: &Path, size: Size) -> Result<Report> {
    let base = crate::scenario::load(&scenarios_dir.join("mine_turn.ron"))?
        .file()
        .clone();
    premises(&base)?;
    let cases: Vec<&Case> = CASES
        .iter()
        .filter(|c| size == Size::Full || QUICK.contains(&c.name))
        .collect();
    let physics: Vec<&Physics> = PHYSICS
        .iter()
        .filter(|p| cases.iter().any(|c| c.physics == p.name))
        .collect();
    // One physics run per variant (no estimator: the truth), on all cores.
    let runs: Vec<(&str, crate::pipeline::Outcome)> = physics
        .par_iter()
        .map(|p| -> Result<_> {
            let s = variant(&base, p, None)?;
            let trace =
                simulate(&s).map_err(|e| crate::Error::Diverged(e.error).context(p.name))?;
            let o = analyse_trace(&s, trace).map_err(|e| crate::Error::from(e).context(p.name))?;
            Ok((p.name, o))
        })
        .collect::<Result<Vec<_>>>()?;
    // Every (case, seed) through the pipeline's estimator over its trace.
    let jobs: Vec<(usize, u64)> = (0..cases.len())
        .flat_map(|c| (1..=SEEDS).map(move |seed| (c, seed)))
        .collect();
    let estimates: Vec<EstimateSummary> = jobs
        .par_iter()
        .map(|&(c, seed)| -> Result<EstimateSummary> {
            let case = cases[c];
            let p = physics
                .iter()
                .find(|p| p.name == case.physics)
                .expect("listed");
            let (_, o) = runs.iter().find(|(n, _)| *n == case.physics).expect("run");
            let mut file = EstimatorFile::default();
            (case.estimator)(&mut file);
            file.seed = seed;
            let sc = variant(&base, p, Some(file)).map_err(|e| e.context(case.name))?;
            // A heading bias b on the fixes: the filter reads θ + b where
            // the trace has θ (its truth, and with it NEES, moves too).
            let est = if case.heading_bias_deg == 0.0 {
                run_estimator(&sc, &o.trace.samples)
            } else {
                let b = case.heading_bias_deg.to_radians();
                let biased: Vec<_> = o
                    .trace
                    .samples
                    .iter()
                    .map(|x| {
                        let mut x = *x;
                        x.kin.theta_rad += b;
                        x
                    })
                    .collect();
                run_estimator(&sc, &biased)
            };
            Ok(est.expect("an estimator section").1)
        })
        .collect::<Result<Vec<_>>>()?;
    let rows: Vec<Vec<Row>> = vec![cases
        .iter()
        .enumerate()
        .map(|(c, case)| {
            let p = physics
                .iter()
                .find(|p| p.name == case.physics)
                .expect("listed");
            let (_, o) = runs.iter().find(|(n, _)| *n == case.physics).expect("run");
            Row {
                group: case.group,
                name: case.name,
                what: p.what.to_string(),
                k_alpha: o.summary.k_alpha.unwrap_or(f64::NAN),
                k_beta: o.summary.k_beta.unwrap_or(f64::NAN),
                gamma_deg: o.summary.steering_deg,
                est: estimates[c * SEEDS as usize..(c + 1) * SEEDS as usize].to_vec(),
            }
        })
        .collect()];
    let mut rows: Vec<Row> = rows.into_iter().flatten().collect();
    let order = |r: &Row| CASES.iter().position(|c| c.name == r.name).unwrap_or(0);
    rows.sort_by_key(order);
    if size == Size::Quick {
        let anchors: BTreeMap<String, CaseFindings> = rows
            .iter()
            .filter(|r| QUICK.contains(&r.name))
            .map(|r| (slug(r.name), CaseFindings::of(r)))
            .collect();
        return Ok(Report::quick("lhd_slip", TITLE, &anchors));
    }
    let mut rep = write(rows)?;
    hunter(scenarios_dir, &mut rep)?;
    Ok(rep)
}

/// Steering gain errors tried on the Hunter SE logs.
const HUNTER_GAINS: [f64; 3] = [0.0, -0.1, -0.2];

/// The estimator over the Hunter SE skidpad logs (`data/hunter_se/`,
/// spec `scenarios/logs/hunter_se.ron`): the pose is the fix (10 Hz,
/// σ = 1 cm, 0.5°), the pose-differentiated speed the odometry, the
/// spec's steering map the steering sensor, read with a gain error of 0,
/// −10 % or −20 %.
fn hunter(scenarios_dir: &Path, rep: &mut Report) -> Result<()> {
    let spec_path = scenarios_dir.join("logs/hunter_se.ron");
    let data = scenarios_dir.join("../data/hunter_se");
    if !spec_path.is_file() || !data.is_dir() {
        return Ok(());
    }
    let spec = crate::log::spec::load_spec(&spec_path)?;
    let mut paths: Vec<_> = std::fs::read_dir(&data)
        .at(&data)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("skidpad") && n.ends_with(".csv"))
        })
        .collect();
    paths.sort();
    let (plans, reference) = crate::measured::logs::prepare(&paths, &spec)?;
    let geometry = spec.geometry();
    let rows = plans
        .par_iter()
        .map(|plan| -> Result<Vec<String>> {
            let log = crate::measured::logs::load(plan, &spec, reference)?;
            let trace = log.trace();
            let samples = &trace.samples;
            let a = crate::analysis::analyse(&geometry, samples, plan.steady_after_s, None, None)?;
            let sum = crate::analysis::Summary::new(&plan.name, "", "", &a, 0.0);
            let n = samples.len().max(2);
            let dt = (samples[n - 1].t_s - samples[0].t_s) / (n - 1) as f64;
            let mut row = vec![
                plan.name.clone(),
                fixed(sum.v_mean_mps, 2),
                fixed(sum.steering_deg, 1),
                fixed_opt(sum.k_alpha, 3),
                fixed_opt(sum.k_beta, 3),
            ];
            for g in HUNTER_GAINS {
                let spec = crate::estimate::EstimatorSpec {
                    seed: 1,
                    model_geometry: geometry,
                    pose_fix: crate::estimate::PoseFixSpec {
                        rate_hz: (1.0 / dt).min(10.0),
                        sigma_xy_m: 0.01,
                        sigma_theta_rad: 0.5f64.to_radians(),
                        latency_s: 0.0,
                        offset_m: 0.0,
                    },
                    odometry: crate::estimate::OdometrySpec {
                        sigma_mps: 0.02,
                        scale_error: 0.0,
                        resolution_mps: 0.0,
                    },
                    steering: crate::estimate::SteeringSensorSpec {
                        sigma_rad: 0.1f64.to_radians(),
                        offset_rad: 0.0,
                        gain_error: g,
                        resolution_rad: 0.0,
                    },
                    gyro: None,
                    tuning: crate::scenario::file::TuningFile::default().spec(),
                    steady_after_s: plan.steady_after_s,
                };
                let mut e = Estimator::new(&spec, dt);
                for x in samples {
                    e.push(x);
                }
                let es = e.summary();
                row.push(fixed_opt(es.k_alpha, 3));
                row.push(fixed_opt(es.k_beta, 3));
            }
            Ok(row)
        })
        .collect::<Result<Vec<_>>>()?;
    let header = [
        "log",
        "v_mean_mps",
        "steering_deg",
        "k_alpha_log",
        "k_beta_log",
        "k_alpha_estimated",
        "k_beta_estimated",
        "k_alpha_estimated_gain_m10",
        "k_beta_estimated_gain_m10",
        "k_alpha_estimated_gain_m20",
        "k_beta_estimated_gain_m20",
    ];
    rep.files
        .push(("hunter_se.csv".into(), csv_text(&header, &rows)));
    let table = md_table(
        &[
            "log",
            "V (m/s)",
            "γ (deg)",
            "k_α log",
            "k_β log",
            "k̂_α",
            "k̂_β",
            "k̂_α, gain −10 %",
            "k̂_β, gain −10 %",
            "k̂_α, gain −20 %",
            "k̂_β, gain −20 %",
        ],
        &rows,
    );
    let text = Fill::new()
        .set("table", table)
        .render("lhd_slip_hunter", HUNTER)
        .map_err(|e| crate::Error::Template(e.to_string()))?;
    let _ = write!(
        rep.markdown,
        "\n## The same estimator on the Hunter SE logs\n\n{text}"
    );
    Ok(())
}

/// The Hunter SE section's text, its table at `{{table}}`.
const HUNTER: &str = include_str!("lhd_slip_hunter.md");

/// A case's key: its name in ASCII, "−" and "+" spelt out.
fn slug(name: &str) -> String {
    let spelt = name.replace('−', " minus ").replace('+', " plus ");
    let mut out = String::new();
    for c in spelt.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

/// (5 %, median, 95 %) over the seeds.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Quantiles {
    /// 5 %.
    pub p05: f64,
    /// Median.
    pub median: f64,
    /// 95 %.
    pub p95: f64,
}

impl Quantiles {
    fn of(s: Option<Spread>) -> Self {
        let (p05, median, p95) = s.unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        Self { p05, median, p95 }
    }
}

/// One case: the emergent k of its physics run and the 16-seed k̂.
#[derive(Debug, Clone, Serialize)]
pub struct CaseFindings {
    /// Group.
    pub group: String,
    /// Name.
    pub name: String,
    /// The physics run's steady articulation angle (deg).
    pub gamma_deg: f64,
    /// Emergent kα.
    pub k_alpha: f64,
    /// Emergent kβ.
    pub k_beta: f64,
    /// k̂α over the seeds.
    pub ka: Quantiles,
    /// k̂β over the seeds.
    pub kb: Quantiles,
    /// Median of the seeds' mean NEES.
    pub nees: f64,
    /// Median of the seeds' mean NIS.
    pub nis: f64,
    /// Seeds whose filter diverged.
    pub diverged: usize,
    /// Median k̂α less that of the noise-only case of its speed and radius
    /// (the tramming or the R = 15 m one); 0 for those.
    pub shift_ka: f64,
    /// The same for k̂β.
    pub shift_kb: f64,
}

impl CaseFindings {
    fn of(r: &Row) -> Self {
        let med =
            |f: &dyn Fn(&EstimateSummary) -> Option<f64>| r.spread(f).map_or(f64::NAN, |s| s.1);
        Self {
            group: r.group.to_string(),
            name: r.name.to_string(),
            gamma_deg: r.gamma_deg,
            k_alpha: r.k_alpha,
            k_beta: r.k_beta,
            ka: Quantiles::of(r.k_alpha()),
            kb: Quantiles::of(r.k_beta()),
            nees: med(&|e| e.nees_mean),
            nis: med(&|e| e.nis_mean),
            diverged: r.diverged(),
            shift_ka: 0.0,
            shift_kb: 0.0,
        }
    }
}

/// What the report finds.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// The anchor cases, which both report sizes run (keys.csv's drift test).
    pub anchors: BTreeMap<String, CaseFindings>,
    /// Every case, by [`slug`] of its name.
    pub cases: BTreeMap<String, CaseFindings>,
    /// Seeds per case.
    pub seeds: u64,
    /// Smallest half-width of a k̂'s 5–95 % range over the R = 15 m and 8 m cases.
    pub spread_lo: f64,
    /// Largest.
    pub spread_hi: f64,
    /// The same over the tramming cases: smallest.
    pub spread_tram_lo: f64,
    /// Largest.
    pub spread_tram_hi: f64,
    /// Largest |k̂ shift| of the two hinge positions at fixed l₁ + l₂.
    pub hinge_shift_max: f64,
    /// 95 % band of a consistent filter's 16-seed mean NEES (5 states).
    pub nees_band: (f64, f64),
    /// The same for NIS (3 measurements).
    pub nis_band: (f64, f64),
    /// Largest |median k̂ − noise-only median k̂| over the tuning cases.
    pub tuning_shift_max: f64,
    /// Median k̂α over the tuning cases: smallest, largest.
    pub tuning_ka: (f64, f64),
    /// Median k̂β over the tuning cases: smallest, largest.
    pub tuning_kb: (f64, f64),
    /// The gyro's shift of k̂α.
    pub gyro_shift: f64,
    /// Largest |Δ emergent k| of the physical candidates (relaxation,
    /// compliance, rough floor, empty bucket; swing against 1 m/s).
    pub physical_shift_max: f64,
    /// Largest |median k̂ − emergent k| over them.
    pub physical_tracking_max: f64,
    /// Slope of k̂α against the fix point's distance behind the rear axle (per m).
    pub fix_slope_per_m: f64,
    /// 1/(l₁ + l₂) of the machine (per m).
    pub fix_slope_predicted_per_m: f64,
    /// The case closest to the paper's pair, by name.
    pub closest: String,
    /// Its distance from (0.6619, 0.1662).
    pub closest_distance: f64,
    /// The tramming case closest to the paper's pair.
    pub tram_closest: String,
    /// Its distance.
    pub tram_closest_distance: f64,
    /// b/γ for a 1° heading bias at the tramming angle.
    pub tram_bias_prediction_per_deg: f64,
    /// Tables.
    #[serde(skip)]
    pub tables: (String, String),
}

const TITLE: &str = "Where the LHD's 66 % / 17 % come from";
const TEMPLATE: &str = include_str!("lhd_slip.md");

fn distance(r: &Row) -> f64 {
    match (r.k_alpha(), r.k_beta()) {
        (Some(a), Some(b)) => (a.1 - TARGET.0).hypot(b.1 - TARGET.1),
        _ => f64::INFINITY,
    }
}

/// "median [5 %, 95 %]" of a spread, to `d` decimals.
fn spread_cell(s: Option<Spread>, d: usize) -> String {
    s.map_or_else(String::new, |(lo, m, hi)| {
        format!("{} [{}, {}]", fixed(m, d), fixed(lo, d), fixed(hi, d))
    })
}

fn write(rows: Vec<Row>) -> Result<Report> {
    let files = vec![("candidates.csv".to_string(), candidates_csv(&rows))];
    let tables = tables(&rows);
    let cases = cases(&rows);
    let findings = findings(&rows, cases, tables)?;
    let markdown = placeholders::render(
        "lhd_slip",
        TEMPLATE,
        &findings,
        &[
            ("table_cases", findings.tables.0.clone()),
            ("table_tuning", findings.tables.1.clone()),
        ],
    )?;
    Ok(Report::from_findings(
        "lhd_slip", markdown, files, &findings,
    ))
}

/// candidates.csv: every case's emergent and estimated k, unrounded.
fn candidates_csv(rows: &[Row]) -> String {
    let header = [
        "group",
        "case",
        "physics",
        "seeds",
        "steering_deg",
        "k_alpha_emergent",
        "k_beta_emergent",
        "k_alpha_estimated_median",
        "k_alpha_estimated_p05",
        "k_alpha_estimated_p95",
        "k_beta_estimated_median",
        "k_beta_estimated_p05",
        "k_beta_estimated_p95",
        "alpha_estimated_mean_deg_median",
        "beta_estimated_mean_deg_median",
        "nees_mean_median",
        "nis_mean_median",
        "diverged_runs",
    ];
    let med = |s: Option<Spread>| s.map(|s| s.1);
    let csv_rows: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let (ka, kb) = (r.k_alpha(), r.k_beta());
            vec![
                r.group.to_string(),
                r.name.to_string(),
                r.what.clone(),
                r.est.len().to_string(),
                crate::format::num(r.gamma_deg),
                crate::format::num(r.k_alpha),
                crate::format::num(r.k_beta),
                crate::format::opt(med(ka)),
                crate::format::opt(ka.map(|s| s.0)),
                crate::format::opt(ka.map(|s| s.2)),
                crate::format::opt(med(kb)),
                crate::format::opt(kb.map(|s| s.0)),
                crate::format::opt(kb.map(|s| s.2)),
                crate::format::opt(med(r.spread(|e| e.alpha_mean_deg))),
                crate::format::opt(med(r.spread(|e| e.beta_mean_deg))),
                crate::format::opt(med(r.spread(|e| e.nees_mean))),
                crate::format::opt(med(r.spread(|e| e.nis_mean))),
                r.diverged().to_string(),
            ]
        })
        .collect();
    csv_text(&header, &csv_rows)
}

/// The cases table and the tuning table, markdown.
fn tables(rows: &[Row]) -> (String, String) {
    let med = |s: Option<Spread>| s.map(|s| s.1);
    let md_rows: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.group.to_string(),
                r.name.to_string(),
                fixed(r.gamma_deg, 2),
                fixed(r.k_alpha, 3),
                fixed(r.k_beta, 3),
                spread_cell(r.k_alpha(), 3),
                spread_cell(r.k_beta(), 3),
                fixed_opt(med(r.spread(|e| e.nees_mean)), 1),
                match r.diverged() {
                    0 => String::new(),
                    n => format!("diverged in {n} of {} seeds", r.est.len()),
                },
            ]
        })
        .collect();
    let tuning: Vec<Vec<String>> = rows
        .iter()
        .filter(|r| r.group == "tuning" || r.name == "noise only")
        .map(|r| {
            vec![
                r.name.to_string(),
                spread_cell(r.k_alpha(), 4),
                spread_cell(r.k_beta(), 4),
                fixed_opt(med(r.spread(|e| e.nees_mean)), 2),
                fixed_opt(med(r.spread(|e| e.nis_mean)), 2),
            ]
        })
        .collect();
    (
        md_table(
            &[
                "group",
                "case",
                "γ (deg)",
                "k_α emergent",
                "k_β emergent",
                "k̂_α median [5 %, 95 %]",
                "k̂_β median [5 %, 95 %]",
                "NEES median",
                "note",
            ],
            &md_rows,
        ),
        md_table(
            &[
                "case",
                "k̂_α median [5 %, 95 %]",
                "k̂_β median [5 %, 95 %]",
                "NEES median",
                "NIS median",
            ],
            &tuning,
        ),
    )
}

/// Every case's findings by slug, with its shift from its group's
/// noise-only reference.
fn cases(rows: &[Row]) -> BTreeMap<String, CaseFindings> {
    let mut cases: BTreeMap<String, CaseFindings> = rows
        .iter()
        .map(|r| (slug(r.name), CaseFindings::of(r)))
        .collect();
    let reference = |group: &str| {
        let name = if group == "tramming" {
            "tramming, noise only"
        } else {
            "noise only"
        };
        cases.get(&slug(name)).map(|c| (c.ka.median, c.kb.median))
    };
    let refs: Vec<Option<(f64, f64)>> = cases.values().map(|c| reference(&c.group)).collect();
    for (c, r) in cases.values_mut().zip(refs) {
        if let Some((a, b)) = r {
            c.shift_ka = c.ka.median - a;
            c.shift_kb = c.kb.median - b;
        }
    }
    cases
}

/// The case named `name` (by its slug) of `cases`.
fn case_named<'a>(
    cases: &'a BTreeMap<String, CaseFindings>,
    name: &str,
) -> Result<&'a CaseFindings> {
    cases
        .get(&slug(name))
        .ok_or_else(|| crate::Error::BadInput(format!("lhd_slip: no case {name:?}")))
}

/// The physical cases' largest change of the emergent k from the base case
/// (the swing against 1 m/s), and the estimate's largest distance from the
/// emergent k among them.
fn physical_shifts(
    cases: &BTreeMap<String, CaseFindings>,
    base: &CaseFindings,
) -> Result<(f64, f64)> {
    let c = |name: &str| case_named(cases, name);
    let physical = [
        "σ = 1 m",
        "articulation 10× softer",
        "rough ±20 %",
        "empty bucket",
    ];
    let mut physical_shift: f64 = 0.0;
    let mut physical_tracking: f64 = 0.0;
    for name in physical {
        let x = c(name)?;
        physical_shift = physical_shift
            .max((x.k_alpha - base.k_alpha).abs())
            .max((x.k_beta - base.k_beta).abs());
        physical_tracking = physical_tracking
            .max((x.ka.median - x.k_alpha).abs())
            .max((x.kb.median - x.k_beta).abs());
    }
    let (swing, v1) = (c("1 m/s, frames swinging ±20°")?, c("1 m/s")?);
    physical_shift = physical_shift
        .max((swing.k_alpha - v1.k_alpha).abs())
        .max((swing.k_beta - v1.k_beta).abs());
    Ok((physical_shift, physical_tracking))
}

/// The report's findings from its rows, its cases and its tables.
fn findings(
    rows: &[Row],
    cases: BTreeMap<String, CaseFindings>,
    tables: (String, String),
) -> Result<Findings> {
    let c = |name: &str| case_named(&cases, name);
    let half = |q: &Quantiles| (q.p95 - q.p05) / 2.0;
    let halves = |tram: bool| -> Vec<f64> {
        cases
            .values()
            .filter(|c| (c.group == "tramming") == tram)
            .flat_map(|c| [half(&c.ka), half(&c.kb)])
            .collect()
    };
    let base = c("noise only")?;
    let tuning_rows: Vec<&CaseFindings> = cases.values().filter(|c| c.group == "tuning").collect();
    let span = |v: &[f64]| {
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let tuning_ka: Vec<f64> = std::iter::once(base.ka.median)
        .chain(
            tuning_rows
                .iter()
                .filter(|c| !c.name.starts_with("gyro"))
                .map(|c| c.ka.median),
        )
        .collect();
    let tuning_kb: Vec<f64> = std::iter::once(base.kb.median)
        .chain(
            tuning_rows
                .iter()
                .filter(|c| !c.name.starts_with("gyro"))
                .map(|c| c.kb.median),
        )
        .collect();
    let (physical_shift, physical_tracking) = physical_shifts(&cases, base)?;
    let closest = rows
        .iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .expect("cases");
    let tram_closest = rows
        .iter()
        .filter(|r| r.group == "tramming")
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .expect("tramming cases");
    let tram = c("tramming, noise only")?;
    Ok(Findings {
        seeds: SEEDS,
        spread_lo: span(&halves(false)).0,
        spread_hi: span(&halves(false)).1,
        spread_tram_lo: span(&halves(true)).0,
        spread_tram_hi: span(&halves(true)).1,
        hinge_shift_max: ["model l₁/l₂ = 1.5/2.1 m", "model l₁/l₂ = 2.1/1.5 m"]
            .iter()
            .map(|n| c(n).map(|x| x.shift_ka.abs().max(x.shift_kb.abs())))
            .collect::<Result<Vec<f64>>>()?
            .into_iter()
            .fold(0.0, f64::max),
        nees_band: crate::estimate::consistency::mean_band_95(5.0, SEEDS as usize),
        nis_band: crate::estimate::consistency::mean_band_95(3.0, SEEDS as usize),
        tuning_shift_max: tuning_rows
            .iter()
            .filter(|c| !c.name.starts_with("gyro"))
            .flat_map(|c| {
                [
                    (c.ka.median - base.ka.median).abs(),
                    (c.kb.median - base.kb.median).abs(),
                ]
            })
            .fold(0.0, f64::max),
        tuning_ka: span(&tuning_ka),
        tuning_kb: span(&tuning_kb),
        gyro_shift: c("gyro 0.05°/s added")?.ka.median - base.ka.median,
        physical_shift_max: physical_shift,
        physical_tracking_max: physical_tracking,
        fix_slope_per_m: (c("fix 2.4 m behind the rear axle")?.ka.median - base.ka.median) / 2.4,
        fix_slope_predicted_per_m: 1.0 / 3.6,
        closest: format!("{} / {}", closest.group, closest.name),
        closest_distance: distance(closest),
        tram_closest: tram_closest.name.to_string(),
        tram_closest_distance: distance(tram_closest),
        tram_bias_prediction_per_deg: 1.0 / tram.gamma_deg,
        anchors: rows
            .iter()
            .filter(|r| QUICK.contains(&r.name))
            .map(|r| (slug(r.name), CaseFindings::of(r)))
            .collect(),
        cases,
        tables,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mine_turn() -> ScenarioFile {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/mine_turn.ron");
        crate::scenario::load(&path).unwrap().file().clone()
    }

    /// Every physics variant applies to mine_turn.ron and passes the
    /// scenario checks, and every case names a listed variant.
    #[test]
    fn every_variant_edits_mine_turn_into_a_valid_scenario() {
        let base = mine_turn();
        for p in PHYSICS {
            variant(&base, p, None).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        }
        for c in CASES {
            assert!(PHYSICS.iter().any(|p| p.name == c.physics), "{}", c.name);
        }
    }

    /// An edit of a part mine_turn.ron does not have fails and names it,
    /// rather than leaving the variant equal to the base.
    #[test]
    fn an_edit_of_a_missing_part_fails_loudly() {
        let mut f = mine_turn();
        let e = remove_patch(&mut f, "ice").unwrap_err().to_string();
        assert!(e.contains("no patch named \"ice\""), "{e}");
        f.vehicle.rear_frame = None;
        assert!(mirror(&mut f).is_err());
        let mut f = mine_turn();
        f.terrain.patches.clear();
        let tram = PHYSICS.iter().find(|p| p.name == "tram").unwrap();
        let e = variant(&f, tram, None).unwrap_err().to_string();
        assert!(
            e.contains("variant tram") && e.contains("\"gravel\""),
            "{e}"
        );
    }

    /// A base that no longer holds what the variants' descriptions state
    /// is refused, naming the premise; mine_turn.ron as committed holds
    /// them all.
    #[test]
    fn a_base_unlike_the_descriptions_is_refused() {
        let mut f = mine_turn();
        premises(&f).unwrap();
        speed(&mut f, 3.0);
        let e = premises(&f).unwrap_err().to_string();
        assert!(e.contains("speed Constant(4.0)"), "{e}");
    }
}
