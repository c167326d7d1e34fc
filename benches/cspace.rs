//! C-space builds and the segment check (written in full later).
fn main() {}
