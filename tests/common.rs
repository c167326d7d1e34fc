//! Helpers: run the binary, read its outputs.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use twolink::Summary;

/// The repository root (where `scenes/` is).
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A `plan` command run in `dir`.
pub fn plan_in(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("plan").expect("the plan binary is built");
    c.current_dir(dir);
    c
}

/// Reads `summary.json` as the library's type and as raw JSON.
pub fn summary(out: &Path) -> (Summary, serde_json::Value) {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json exists");
    (
        serde_json::from_str(&text).expect("summary.json parses as Summary"),
        serde_json::from_str(&text).unwrap(),
    )
}

/// Decodes a PNG and returns its size.
pub fn png_size(path: &Path) -> (u32, u32) {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let dec = png::Decoder::new(std::io::BufReader::new(f));
    let mut reader = dec.read_info().unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info =
        reader.next_frame(&mut buf).unwrap_or_else(|e| panic!("{}: bad PNG data: {e}", path.display()));
    // not a blank picture: some pixels are not white
    assert!(buf[..info.buffer_size()].iter().any(|&b| b < 200), "{} is blank", path.display());
    (info.width, info.height)
}

/// Parses a 2-D uint8 `.npy` file: shape and data.
pub fn read_npy_u8(path: &Path) -> ([usize; 2], Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "npy magic and version 1.0");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "header is 64-byte aligned");
    let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    assert!(header.contains("'descr': '|u1'") && header.contains("'fortran_order': False"), "{header}");
    let shape = header.split("'shape': (").nth(1).unwrap().split(')').next().unwrap();
    let dims: Vec<usize> =
        shape.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse().unwrap()).collect();
    ([dims[0], dims[1]], bytes[10 + len..].to_vec())
}
