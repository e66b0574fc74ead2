//! Module catalog and assemblies (work in progress in this commit).
