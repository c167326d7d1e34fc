//! Integration tests of `twolink-cspace`: the builders against an independent brute-force
//! reference written here (polygon clipping and point–rectangle distances on `kin`'s link
//! corners), against parry (the crate's exact checker), certified soundness by dense sampling,
//! tip vs the thesis' IK transform, scene-file parsing, images, and bad input.

mod checker;
mod common;
mod exact;
mod proptests;
mod reference;
mod scene_files;
mod tip_ik;
