//! All IK solutions of a target pose (work in progress in this commit).
