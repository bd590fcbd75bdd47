//! Independent analytical oracles for the TrainTrack model tests.
//!
//! Nothing here calls into `traintrack::model` except the small run helpers in [`sim`] and the
//! frequency-domain solve of a track's own matrices in [`frequency`]:
//! every reference value is computed from closed forms (model.md section 7) or from
//! textbook linear algebra on matrices derived here from first principles.
#![allow(dead_code)]

pub mod beam;
pub mod frequency;
pub mod poly;
pub mod sim;
pub mod vehicle;

/// Prints a harvestable line and returns the error, so callers can assert on it.
pub fn report(name: &str, error_pct: f64) -> f64 {
    println!("ORACLE {name}: error = {error_pct:.4e} %");
    error_pct
}

/// Prints a harvestable line for a quantity that is not an error percentage.
pub fn report_value(name: &str, what: &str, value: f64) {
    println!("ORACLE {name}: {what} = {value:.6e}");
}
