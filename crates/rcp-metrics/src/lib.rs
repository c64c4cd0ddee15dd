//! Closed-form RCP metrics (work in progress).
