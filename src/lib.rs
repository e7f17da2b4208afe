//! # cosim
//!
//! Co-simulation of the kinematic slip model of Gutiérrez, Apostolopoulos &
//! Gordillo (Autonomous Robots 23, 2007) against rigid-body physics.
//!
//! The paper compares three steering geometries — Ackermann (AS), articulated
//! (RS) and explicit / double Ackermann (ES) — by a Positioning Error Ratio,
//! PER = 1 − R_slip / R_ideal, with the slip angles α (rear) and β (front)
//! imposed as fixed fractions of the steering angle. cosim lets the slip
//! angles emerge from tyre forces on terrain of varying friction (rapier2d),
//! measures them, feeds them into the paper's kinematic model and compares
//! its prediction with the simulated path.
//!
//! Data flows one way: scenario → physics → trace → analysis → report.
//! [`kinematics`] holds the paper's models and knows nothing of physics.

#![warn(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod kinematics;
pub mod paper;
pub mod physics;
pub mod report;
pub mod scenario;
pub mod simulate;
pub mod sweep;
pub mod validate;

/// The one precision of cosim: trajectory errors of millimetres over
/// hundreds of metres need f64.
pub type Real = f64;
