//! ARX identification (paper §III.C).
