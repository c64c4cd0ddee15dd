//! The nonlinear F-16 model (work in progress).
