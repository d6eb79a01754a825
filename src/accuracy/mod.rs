//! Accuracy measurement: image-difference metrics against a reference render
//! ([`metrics`]: CIEDE2000, relative RMSE, Stokes-component error, noise estimates from two
//! independent half-sample renders) and log–log SVG charts of error against time or
//! parameter ([`plot`]).

pub mod chart;
pub mod metrics;
pub mod plot;
pub mod reference;
pub mod stability;
