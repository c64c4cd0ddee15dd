//! C2 link models (work in progress).
