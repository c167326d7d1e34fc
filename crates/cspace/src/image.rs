//! Workspace occupancy images, read the way ROS `map_server` reads a map: a PGM (P2/P5) or PNG
//! image, a resolution (metres per pixel), the world pose `[x, y, yaw]` of the lower-left corner
//! of the lower-left pixel, `negate`, `occupied_thresh`, `free_thresh` and `mode`; either inline
//! or from a map YAML file. Pixel value `x` (channels averaged) → occupancy
//! `p = (255 − x)/255` (`x/255` when negated); `p > occupied_thresh` is occupied, `p < free_thresh`
//! free, anything else unknown (an obstacle unless `unknown = "free"`).
//!
//! The occupied pixels become axis-aligned rectangles (in the image frame) merged from runs: each
//! image row's runs of occupied pixels, stacked upward while the next row has the same run. The
//! rectangles cover exactly the occupied pixels.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use twolink_kin::{Point2, Vector2};

use crate::error::{Error, ObstacleRef, Result};
use crate::fingerprint::Fnv64;
use crate::geom::ConvexPolygon;
use crate::spec::{ImageSpec, MapMode, Unknown};

/// The largest image accepted, pixels.
const MAX_PIXELS: usize = 64 * 1024 * 1024;

/// A loaded occupancy image: its occupied area as rectangles in the workspace.
#[derive(Clone, Debug)]
pub(crate) struct OccupancyImage {
    /// The occupied area: rectangles in the workspace, counter-clockwise.
    pub pieces: Vec<ConvexPolygon>,
    /// Stable hash of the occupancy bits and the placement (not of the path).
    pub canon: u64,
}

#[derive(Deserialize)]
struct MapYaml {
    image: PathBuf,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(default)]
    negate: Option<Flag>,
    #[serde(default)]
    occupied_thresh: Option<f64>,
    #[serde(default)]
    free_thresh: Option<f64>,
    #[serde(default)]
    mode: Option<MapMode>,
}

/// map_server writes `negate: 0`; accept a number or a boolean.
#[derive(Deserialize)]
#[serde(untagged)]
enum Flag {
    Bool(bool),
    Int(i64),
}

/// The resolved placement and thresholds of an image.
struct Placement {
    image: PathBuf,
    resolution_m: f64,
    origin: Point2,
    yaw_rad: f64,
    negate: bool,
    occupied_thresh: f64,
    free_thresh: f64,
    mode: MapMode,
}

/// Resolves a path against a base directory (absolute paths are kept).
fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() { p.to_path_buf() } else { base.join(p) }
}

fn placement(who: &ObstacleRef, spec: &ImageSpec, base_dir: &Path) -> Result<Placement> {
    if let Some(yaml) = &spec.yaml {
        let inline = [
            ("image", spec.image.is_some()),
            ("resolution_m", spec.resolution_m.is_some()),
            ("origin_m", spec.origin_m.is_some()),
            ("yaw_rad", spec.yaw_rad.is_some()),
            ("negate", spec.negate.is_some()),
            ("occupied_thresh", spec.occupied_thresh.is_some()),
            ("free_thresh", spec.free_thresh.is_some()),
            ("mode", spec.mode.is_some()),
        ];
        if let Some((field, _)) = inline.iter().find(|(_, given)| *given) {
            return Err(who.bad_field(*field, "must not be given together with yaml (the YAML file sets it)"));
        }
        let path = resolve(base_dir, yaml);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::Image {
            obstacle: who.clone(),
            path: path.clone(),
            problem: e.to_string(),
        })?;
        let m: MapYaml = serde_saphyr::from_str(&text).map_err(|e| Error::Image {
            obstacle: who.clone(),
            path: path.clone(),
            problem: format!("not a map_server YAML file: {e}"),
        })?;
        let yaml_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        if m.origin.len() != 3 {
            return Err(who.bad_field(
                format!("yaml ({}): origin", path.display()),
                format!("must be [x, y, yaw], got {} numbers", m.origin.len()),
            ));
        }
        let negate = match m.negate {
            None | Some(Flag::Bool(false)) | Some(Flag::Int(0)) => false,
            Some(Flag::Bool(true)) | Some(Flag::Int(1)) => true,
            Some(Flag::Int(v)) => {
                return Err(who.bad_value(
                    format!("yaml ({}): negate", path.display()),
                    v as f64,
                    "must be 0 or 1",
                ));
            }
        };
        Ok(Placement {
            image: resolve(&yaml_dir, &m.image),
            resolution_m: m.resolution,
            origin: Point2::new(m.origin[0], m.origin[1]),
            yaw_rad: m.origin[2],
            negate,
            occupied_thresh: m.occupied_thresh.unwrap_or(0.65),
            free_thresh: m.free_thresh.unwrap_or(0.196),
            mode: m.mode.unwrap_or_default(),
        })
    } else {
        let missing = |field: &str| who.bad_field(field, "is required (or give yaml = \"map.yaml\")");
        let image = spec.image.as_ref().ok_or_else(|| missing("image"))?;
        let origin = spec.origin_m.ok_or_else(|| missing("origin_m"))?;
        Ok(Placement {
            image: resolve(base_dir, image),
            resolution_m: spec.resolution_m.ok_or_else(|| missing("resolution_m"))?,
            origin: Point2::new(origin[0], origin[1]),
            yaw_rad: spec.yaw_rad.unwrap_or(0.0),
            negate: spec.negate.unwrap_or(false),
            occupied_thresh: spec.occupied_thresh.unwrap_or(0.65),
            free_thresh: spec.free_thresh.unwrap_or(0.196),
            mode: spec.mode.unwrap_or_default(),
        })
    }
}

/// Loads and validates an image obstacle.
pub(crate) fn load(who: &ObstacleRef, spec: &ImageSpec, base_dir: &Path) -> Result<OccupancyImage> {
    let p = placement(who, spec, base_dir)?;
    let res = who.positive("resolution_m", p.resolution_m)?;
    who.finite("origin_m[0]", p.origin.x)?;
    who.finite("origin_m[1]", p.origin.y)?;
    who.finite("yaw_rad", p.yaw_rad)?;
    for (field, v) in [("occupied_thresh", p.occupied_thresh), ("free_thresh", p.free_thresh)] {
        who.finite(field, v)?;
        if !(0.0..=1.0).contains(&v) {
            return Err(who.bad_value(field, v, "must lie in [0, 1]"));
        }
    }
    if p.free_thresh > p.occupied_thresh {
        return Err(who.bad_value(
            "free_thresh",
            p.free_thresh,
            format!("must not exceed occupied_thresh = {}", p.occupied_thresh),
        ));
    }
    let bytes = std::fs::read(&p.image).map_err(|e| Error::Image {
        obstacle: who.clone(),
        path: p.image.clone(),
        problem: e.to_string(),
    })?;
    let img_err = |problem: String| Error::Image { obstacle: who.clone(), path: p.image.clone(), problem };
    let px = if bytes.starts_with(b"P2") || bytes.starts_with(b"P5") {
        decode_pgm(&bytes).map_err(img_err)?
    } else if bytes.starts_with(b"\x89PNG") {
        decode_png(&bytes).map_err(img_err)?
    } else {
        return Err(img_err("not a PGM (P2/P5) or PNG image".into()));
    };
    let unknown_occupied = spec.unknown.unwrap_or_default() == Unknown::Obstacle;
    let occupied: Vec<bool> = px
        .gray_alpha
        .iter()
        .map(|&(x, alpha)| {
            let (p_occ, unknown) = match p.mode {
                MapMode::Raw => (f64::from(x) / 100.0, x > 100),
                MapMode::Trinary | MapMode::Scale => {
                    let v = f64::from(x) / 255.0;
                    (if p.negate { v } else { 1.0 - v }, p.mode == MapMode::Scale && alpha < 255)
                }
            };
            if unknown {
                unknown_occupied
            } else if p_occ > p.occupied_thresh {
                true
            } else if p_occ < p.free_thresh {
                false
            } else {
                unknown_occupied
            }
        })
        .collect();
    let [w, h] = px.size;
    let mut hash = Fnv64::new();
    hash.write_str("image");
    hash.write_u64(w as u64);
    hash.write_u64(h as u64);
    for bits in occupied.chunks(64) {
        hash.write_u64(bits.iter().enumerate().fold(0u64, |a, (k, &b)| a | (u64::from(b) << k)));
    }
    for v in [res, p.origin.x, p.origin.y, p.yaw_rad] {
        hash.write_f64(v);
    }
    let (s, c) = p.yaw_rad.sin_cos();
    let to_world = |gx: usize, gy: usize| {
        let local = Vector2::new(gx as f64 * res, gy as f64 * res);
        p.origin + Vector2::new(c * local.x - s * local.y, s * local.x + c * local.y)
    };
    let pieces = merge_rectangles(&occupied, w, h)
        .into_iter()
        .map(|[x0, x1, y0, y1]| {
            ConvexPolygon::new_unchecked(vec![
                to_world(x0, y0),
                to_world(x1, y0),
                to_world(x1, y1),
                to_world(x0, y1),
            ])
        })
        .collect();
    Ok(OccupancyImage { pieces, canon: hash.finish() })
}

/// Occupied pixels (row-major, row 0 at the top) → rectangles `[x0, x1, y0, y1]` in pixel units
/// of the grid frame (x right, y up from the bottom row), half-open.
fn merge_rectangles(occupied: &[bool], w: usize, h: usize) -> Vec<[usize; 4]> {
    let mut done = Vec::new();
    // open rectangles: (x0, x1, y0), extended while the next row has exactly the same run
    let mut open: Vec<(usize, usize, usize)> = Vec::new();
    for gy in 0..h {
        let row = &occupied[(h - 1 - gy) * w..(h - gy) * w];
        let mut runs = Vec::new();
        let mut x = 0;
        while x < w {
            if row[x] {
                let x0 = x;
                while x < w && row[x] {
                    x += 1;
                }
                runs.push((x0, x));
            } else {
                x += 1;
            }
        }
        let mut next_open = Vec::with_capacity(runs.len());
        for &(x0, x1) in &runs {
            match open.iter().position(|&(a, b, _)| a == x0 && b == x1) {
                Some(k) => next_open.push(open.swap_remove(k)),
                None => next_open.push((x0, x1, gy)),
            }
        }
        done.extend(open.drain(..).map(|(x0, x1, y0)| [x0, x1, y0, gy]));
        open = next_open;
    }
    done.extend(open.into_iter().map(|(x0, x1, y0)| [x0, x1, y0, h]));
    done.sort_unstable();
    done
}

/// Decoded pixels: `(grey 0–255, alpha 0–255)`, row-major from the top.
struct Pixels {
    size: [usize; 2],
    gray_alpha: Vec<(u8, u8)>,
}

fn decode_pgm(bytes: &[u8]) -> Result<Pixels, String> {
    let ascii = bytes.starts_with(b"P2");
    let mut pos = 2;
    let mut header = [0usize; 3];
    for h in &mut header {
        // skip whitespace and comments
        loop {
            match bytes.get(pos) {
                Some(b) if b.is_ascii_whitespace() => pos += 1,
                Some(b'#') => {
                    while bytes.get(pos).is_some_and(|&b| b != b'\n') {
                        pos += 1;
                    }
                }
                _ => break,
            }
        }
        let start = pos;
        while bytes.get(pos).is_some_and(u8::is_ascii_digit) {
            pos += 1;
        }
        *h = std::str::from_utf8(&bytes[start..pos])
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| "PGM header: expected width, height and maxval".to_string())?;
    }
    let [w, h, maxval] = header;
    if w == 0 || h == 0 || w.saturating_mul(h) > MAX_PIXELS {
        return Err(format!("PGM size {w}×{h} is empty or larger than {MAX_PIXELS} pixels"));
    }
    if maxval == 0 || maxval > 65535 {
        return Err(format!("PGM maxval {maxval} must be in 1..=65535"));
    }
    let n = w * h;
    let samples: Vec<usize> = if ascii {
        let text = std::str::from_utf8(&bytes[pos..]).map_err(|_| "P2 data is not ASCII".to_string())?;
        let v: Vec<usize> = text
            .split_ascii_whitespace()
            .take(n)
            .map(|t| t.parse().map_err(|_| format!("P2 sample {t:?} is not a number")))
            .collect::<Result<_, _>>()?;
        v
    } else {
        pos += 1; // the single whitespace byte after maxval
        let wide = maxval > 255;
        let need = n * if wide { 2 } else { 1 };
        let data = bytes.get(pos..pos + need).ok_or_else(|| format!("P5 data: expected {need} bytes"))?;
        if wide {
            data.chunks_exact(2).map(|b| usize::from(u16::from_be_bytes([b[0], b[1]]))).collect()
        } else {
            data.iter().map(|&b| usize::from(b)).collect()
        }
    };
    if samples.len() != n {
        return Err(format!("PGM data: expected {n} samples, got {}", samples.len()));
    }
    if let Some(&bad) = samples.iter().find(|&&v| v > maxval) {
        return Err(format!("PGM sample {bad} exceeds maxval {maxval}"));
    }
    let gray_alpha = samples.iter().map(|&v| (((v * 255 + maxval / 2) / maxval) as u8, 255)).collect();
    Ok(Pixels { size: [w, h], gray_alpha })
}

fn decode_png(bytes: &[u8]) -> Result<Pixels, String> {
    let mut decoder = png::Decoder::new(Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| format!("PNG: {e}"))?;
    let (w, h) = reader.info().size();
    let (w, h) = (w as usize, h as usize);
    if w.saturating_mul(h) > MAX_PIXELS {
        return Err(format!("PNG size {w}×{h} is larger than {MAX_PIXELS} pixels"));
    }
    let size = reader.output_buffer_size().ok_or_else(|| "PNG: image too large".to_string())?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| format!("PNG: {e}"))?;
    let (color, depth) = reader.output_color_type();
    if depth != png::BitDepth::Eight {
        return Err(format!("PNG: unsupported bit depth {depth:?} after expansion"));
    }
    let channels = color.samples();
    let line = info.line_size;
    let mut gray_alpha = Vec::with_capacity(w * h);
    for y in 0..h {
        let row = &buf[y * line..y * line + w * channels];
        for px in row.chunks_exact(channels) {
            let (sum, n_color, alpha) = match color {
                png::ColorType::Grayscale => (u32::from(px[0]), 1, 255),
                png::ColorType::GrayscaleAlpha => (u32::from(px[0]), 1, px[1]),
                png::ColorType::Rgb => (px[..3].iter().map(|&v| u32::from(v)).sum(), 3, 255),
                png::ColorType::Rgba => (px[..3].iter().map(|&v| u32::from(v)).sum(), 3, px[3]),
                png::ColorType::Indexed => return Err("PNG: palette not expanded".into()),
            };
            gray_alpha.push(((sum / n_color) as u8, alpha));
        }
    }
    Ok(Pixels { size: [w, h], gray_alpha })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_merge_into_rectangles_covering_the_pixels() {
        // 4 wide, 3 high; row 0 is the top
        #[rustfmt::skip]
        let occ = [
            false, true, true, false,
            false, true, true, true,
            false, true, true, false,
        ].to_vec();
        let rects = merge_rectangles(&occ, 4, 3);
        let area: usize = rects.iter().map(|r| (r[1] - r[0]) * (r[3] - r[2])).sum();
        assert_eq!(area, 7);
        // bottom row (gy 0) is the last image row
        assert!(rects.contains(&[1, 3, 0, 1]));
        assert!(rects.contains(&[1, 4, 1, 2]));
        assert!(rects.contains(&[1, 3, 2, 3]));
        let full = merge_rectangles(&[true; 6], 3, 2);
        assert_eq!(full, vec![[0, 3, 0, 2]]);
    }

    #[test]
    fn pgm_ascii_and_binary_agree() {
        let p2 = b"P2\n# c\n3 2\n255\n0 128 255\n255 255 0\n";
        let mut p5 = b"P5 3 2 255\n".to_vec();
        p5.extend([0u8, 128, 255, 255, 255, 0]);
        let a = decode_pgm(p2).unwrap();
        let b = decode_pgm(&p5).unwrap();
        assert_eq!(a.size, [3, 2]);
        assert_eq!(a.gray_alpha, b.gray_alpha);
        assert_eq!(a.gray_alpha[1], (128, 255));
        assert!(decode_pgm(b"P5 3 2 255\n\x00").is_err());
        assert!(decode_pgm(b"P2 0 2 255\n").is_err());
    }
}
