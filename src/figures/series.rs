//! The time-series figures of one query: `tracking_<k>.png` (per joint the reference against the
//! measured angle, the tracking error, the controller outputs; as the thesis' figs. 6.21–6.23)
//! and `torque_<k>.png` (the inverse-dynamics torque along the reference and the motor torque of
//! the run), both as stacks of [`Panels`].

use plotters::coord::Shift;
use plotters::prelude::*;

use twolink_ctrl::TorqueProfile;
use twolink_sim::Run;

use super::{DrawResult, FONT, Figure};

/// One line of a panel.
pub(crate) struct Line {
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

/// One panel: a title, a y axis and lines over time.
pub(crate) struct Panel {
    pub title: String,
    pub y_desc: String,
    pub lines: Vec<Line>,
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let pts = p.lines.iter().flat_map(|l| l.points.iter());
    let (mut t0, mut t1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(t, y) in pts {
        if t.is_finite() && y.is_finite() {
            t0 = t0.min(t);
            t1 = t1.max(t);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if t0.partial_cmp(&t1) != Some(std::cmp::Ordering::Less) {
        (t0, t1) = (0.0, 1.0);
    }
    if y0.partial_cmp(&y1) != Some(std::cmp::Ordering::Less) {
        let c = if y0.is_finite() { y0 } else { 0.0 };
        (y0, y1) = (c - 1.0, c + 1.0);
    }
    let pad = 0.06 * (y1 - y0);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 16))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, (y0 - pad)..(y1 + pad))?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc("t (s)")
        .y_desc(p.y_desc.as_str())
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .draw()?;
    for l in &p.lines {
        let color = l.color;
        let s = if l.dashed {
            chart.draw_series(DashedLineSeries::new(l.points.iter().copied(), 6, 4, color.stroke_width(2)))?
        } else {
            chart.draw_series(LineSeries::new(l.points.iter().copied(), color.stroke_width(2)))?
        };
        s.label(l.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 12))
        .draw()?;
    Ok(())
}

/// A stack of panels with a title.
pub(crate) struct Panels {
    pub title: String,
    pub panels: Vec<Panel>,
    pub width: u32,
    pub panel_height: u32,
}

impl Figure for Panels {
    fn size(&self) -> (u32, u32) {
        (self.width, 40 + self.panel_height * self.panels.len().max(1) as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let root = root.titled(&self.title, (FONT, 20))?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        for (a, p) in areas.iter().zip(&self.panels) {
            draw_panel(a, p)?;
        }
        Ok(())
    }
}

/// Every `stride`-th point of a series, and the last, so that at most about `max` remain.
pub(crate) fn thin<T: Copy>(v: &[T], max: usize) -> Vec<T> {
    if v.len() <= max {
        return v.to_vec();
    }
    let stride = v.len().div_ceil(max);
    let mut out: Vec<T> = v.iter().step_by(stride).copied().collect();
    if let Some(last) = v.last()
        && !(v.len() - 1).is_multiple_of(stride)
    {
        out.push(*last);
    }
    out
}

/// `tracking_<k>`: per joint the reference against the measured angle, the tracking error and
/// the controller output of the run on the `plant` plant.
pub(crate) fn tracking(k: usize, plant: &str, run: &Run) -> Panels {
    let s = thin(&run.samples, 2500);
    let c_ref = RGBColor(31, 119, 180);
    let c_meas = RGBColor(214, 39, 40);
    let joint = |j: usize| Panel {
        title: format!("joint {}: reference and measured angle", j + 1),
        y_desc: format!("q{} (rad)", j + 1),
        lines: vec![
            Line {
                label: "reference".into(),
                color: c_ref,
                points: s.iter().map(|x| (x.t_s, x.reference.q[j])).collect(),
                dashed: false,
            },
            Line {
                label: "measured".into(),
                color: c_meas,
                points: s.iter().map(|x| (x.t_s, x.measured[j])).collect(),
                dashed: true,
            },
        ],
    };
    let pair = |title: &str, y: &str, f: &dyn Fn(&twolink_sim::RunSample, usize) -> f64| Panel {
        title: title.into(),
        y_desc: y.into(),
        lines: (0..2)
            .map(|j| Line {
                label: format!("joint {}", j + 1),
                color: [c_ref, RGBColor(44, 160, 44)][j],
                points: s.iter().map(|x| (x.t_s, f(x, j))).collect(),
                dashed: false,
            })
            .collect(),
    };
    Panels {
        title: format!("Query {k}: tracking on the {plant} plant"),
        panels: vec![
            joint(0),
            joint(1),
            pair("tracking error (reference − true angle)", "error (rad)", &|x, j| {
                x.reference.q[j] - x.q[j]
            }),
            pair("controller output u", "u", &|x, j| x.feedback[j].u),
        ],
        width: 1000,
        panel_height: 250,
    }
}

/// `torque_<k>`: per joint the inverse-dynamics torque along the reference and, with a run, the
/// motor torque.
pub(crate) fn torque(k: usize, torque: &TorqueProfile, run: Option<&Run>) -> Panels {
    let idx: Vec<usize> = thin(&(0..torque.t_s.len()).collect::<Vec<_>>(), 2500);
    let panels = (0..2)
        .map(|j| {
            let mut lines = vec![Line {
                label: "inverse dynamics along the reference".into(),
                color: RGBColor(31, 119, 180),
                points: idx.iter().map(|&i| (torque.t_s[i], torque.torque_nm[i][j])).collect(),
                dashed: false,
            }];
            if let Some(run) = run {
                lines.push(Line {
                    label: "motor torque of the run".into(),
                    color: RGBColor(214, 39, 40),
                    points: thin(&run.samples, 2500).iter().map(|x| (x.t_s, x.torque_nm[j])).collect(),
                    dashed: true,
                });
            }
            Panel { title: format!("joint {} torque", j + 1), y_desc: format!("τ{} (N·m)", j + 1), lines }
        })
        .collect();
    Panels { title: format!("Query {k}: joint torques"), panels, width: 1000, panel_height: 280 }
}
