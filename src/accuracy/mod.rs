//! Measuring the renderer: image-difference metrics against a reference render
//! ([`metrics`]: CIEDE2000, relative RMSE, Stokes-component error, noise estimates from two
//! independent half-sample renders), full-model references ([`reference`]), every model
//! choice's error against time ([`chart`]), the sweep where methods fail ([`stability`]),
//! log–log SVG charts ([`plot`]), and the speed the kernels alone would allow ([`bound`]:
//! profiling that walks paths a second time, so it lives here and not in `render`).

pub mod allocation;
pub mod bound;
pub mod chart;
pub mod clean;
pub mod metrics;
pub mod plot;
pub mod reference;
pub mod regions;
pub mod stability;
