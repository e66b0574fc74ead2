//! Self-collision checks (work in progress in this commit).
