//! The figures, drawn with plotters: `cspace.png` (obstacle cells, roadmap, paths, like thesis
//! fig. 4.7), `workspace.png` (obstacles, reachable annulus, the arm at each waypoint, the tip
//! path), per query `tracking_<k>.png` (reference vs measured, error, controller output, like
//! figs. 6.21–6.23) and `torque_<k>.png`; each also as SVG.
//!
//! Text is drawn by plotters' pure-Rust `ab_glyph` renderer with DejaVu Sans embedded in the
//! binary (the `dejavu` crate): no system fonts, no fontconfig. PNGs are encoded from the bitmap
//! buffer with the `png` crate.

mod cspace;
mod series;
mod workspace;

use std::error::Error as StdError;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) use cspace::{CSpaceFigure, QueryMarks};
pub(crate) use series::{Line, Panel, Panels, thin, torque, tracking};
pub(crate) use workspace::{WorkspaceFigure, WsQuery};

use crate::output::Staging;
use crate::{Error, Result};

/// What a figure's drawing code returns.
pub(crate) type DrawResult = std::result::Result<(), Box<dyn StdError>>;

/// A figure that can be drawn on any plotters backend.
pub(crate) trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// The font family every figure uses.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the embedded DejaVu Sans (regular and bold) as plotters' `sans-serif` family, once
/// per process. The figures call it themselves; anything else drawing with plotters in the same
/// process — criterion's plots in `benches/` — needs it too, because the workspace builds plotters
/// with its pure-Rust text renderer (`ab_glyph`), which has no system fonts to fall back on.
///
/// ```
/// twolink::register_fonts();
/// twolink::register_fonts(); // again: a no-op
/// ```
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TTF shipped by the dejavu crate; a failure would leave text
        // undrawn and be reported by the first figure.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Draws `fig` into `<stem>.png` (and `<stem>.svg` when `svg`) in the staging folder.
pub(crate) fn render(staging: &mut Staging, stem: &str, fig: &impl Figure, svg: bool) -> Result<()> {
    register_fonts();
    let (w, h) = fig.size();
    let name = format!("{stem}.png");
    let fail = |name: &str, e: &dyn std::fmt::Display| Error::Figure {
        name: name.to_string(),
        problem: e.to_string(),
    };
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&name, &e))?;
        fig.draw(&root).map_err(|e| fail(&name, &e))?;
        root.present().map_err(|e| fail(&name, &e))?;
    }
    let mut file = staging.create(&name)?;
    let mut enc = png::Encoder::new(&mut file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Balanced);
    let mut writer = enc.write_header().map_err(|e| fail(&name, &e))?;
    writer.write_image_data(&buf).map_err(|e| fail(&name, &e))?;
    writer.finish().map_err(|e| fail(&name, &e))?;
    if svg {
        let name = format!("{stem}.svg");
        let path = staging.path(&name);
        let root = SVGBackend::new(&path, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&name, &e))?;
        fig.draw(&root).map_err(|e| fail(&name, &e))?;
        root.present().map_err(|e| fail(&name, &e))?;
    }
    Ok(())
}

/// The colour of path/query `k`.
pub(crate) fn query_color(k: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    C[k % C.len()]
}
