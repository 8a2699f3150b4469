//! H∞, H2 and mixed H2/H∞ synthesis (paper §III.A–B, D).
