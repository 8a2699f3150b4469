//! aeroctl pipeline library.
