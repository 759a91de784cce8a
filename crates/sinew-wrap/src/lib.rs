//! sinew-wrap
