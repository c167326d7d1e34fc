//! `workspace.png`: the arm's plane, metres: the reachable annulus, the obstacles (with the
//! taught touch points), the arm drawn at each waypoint of each found path, the reference tip
//! path and, after a run, the measured one.

use plotters::coord::Shift;
use plotters::prelude::*;
use twolink_cspace::{Obstacles, Outline};
use twolink_kin::{Arm, JointPos, Point2};

use super::{DrawResult, FONT, Figure, query_color};

/// One query on the workspace picture.
pub(crate) struct WsQuery {
    pub index: usize,
    pub waypoints: Vec<JointPos>,
    pub reference_tip: Vec<Point2>,
    pub measured_tip: Option<Vec<Point2>>,
    pub goal_xy: Option<Point2>,
}

pub(crate) struct WorkspaceFigure<'a> {
    pub arm: &'a Arm,
    pub obstacles: &'a Obstacles,
    pub queries: Vec<WsQuery>,
    pub title: String,
}

fn circle(r: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (r * a.cos(), r * a.sin())
        })
        .collect()
}

fn xy(p: &Point2) -> (f64, f64) {
    (p.x, p.y)
}

impl Figure for WorkspaceFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (860, 860)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let arm = self.arm;
        let reach = arm.reach_max_m();
        let [l1, l2] = *arm.links();
        let extent = reach.max(l1.overhang_m + l1.width_m) + l2.width_m + 0.08;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(-extent..extent, -extent..extent)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .draw()?;
        // the reachable annulus: shade it, then clear the inner hole
        let annulus = RGBColor(225, 240, 225);
        chart
            .draw_series(std::iter::once(Polygon::new(circle(reach, 180), annulus.filled())))?
            .label(format!("reachable: {:.2}–{:.2} m", arm.reach_min_m(), reach))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], annulus.filled()));
        if arm.reach_min_m() > 0.0 {
            chart
                .draw_series(std::iter::once(Polygon::new(circle(arm.reach_min_m(), 90), WHITE.filled())))?;
        }
        // obstacles
        let obst = RGBColor(120, 120, 120);
        let mut labelled = false;
        for o in self.obstacles.iter() {
            let polys = o.outline().to_polygons(72);
            if matches!(o.outline(), Outline::JointBox { .. }) {
                continue;
            }
            for poly in polys {
                let pts: Vec<(f64, f64)> = poly.iter().map(xy).collect();
                let s = chart.draw_series(std::iter::once(Polygon::new(pts, obst.filled())))?;
                if !labelled {
                    s.label("obstacles")
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], obst.filled()));
                    labelled = true;
                }
            }
            if let Some(tips) = o.taught_tips() {
                chart
                    .draw_series(tips.iter().map(|p| Cross::new(xy(p), 5, BLACK.stroke_width(2))))?
                    .label("taught touch points")
                    .legend(|(x, y)| Cross::new((x + 7, y), 4, BLACK.stroke_width(2)));
            }
        }
        // base
        chart.draw_series(std::iter::once(Circle::new((0.0, 0.0), 6, BLACK.filled())))?;
        // each query: the arm at each waypoint (lighter at the start), tip paths
        for q in &self.queries {
            let color = query_color(q.index);
            let n = q.waypoints.len().max(2) as f64;
            for (w, config) in q.waypoints.iter().enumerate() {
                let alpha = 0.25 + 0.5 * w as f64 / (n - 1.0);
                for link in arm.link_corners(*config) {
                    let pts: Vec<(f64, f64)> = link.iter().map(xy).collect();
                    chart.draw_series(std::iter::once(Polygon::new(
                        pts.clone(),
                        color.mix(alpha * 0.5).filled(),
                    )))?;
                    let mut closed = pts;
                    closed.push(closed[0]);
                    chart.draw_series(std::iter::once(PathElement::new(
                        closed,
                        color.mix(alpha).stroke_width(1),
                    )))?;
                }
                chart.draw_series(std::iter::once(Circle::new(
                    xy(&arm.elbow(*config)),
                    3,
                    color.filled(),
                )))?;
            }
            if !q.reference_tip.is_empty() {
                chart
                    .draw_series(LineSeries::new(q.reference_tip.iter().map(xy), color.stroke_width(2)))?
                    .label(format!("query {}: reference tip path", q.index))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
            }
            if let Some(m) = &q.measured_tip {
                let dark = RGBColor(color.0 / 2, color.1 / 2, color.2 / 2);
                chart
                    .draw_series(DashedLineSeries::new(m.iter().map(xy), 6, 4, dark.stroke_width(2)))?
                    .label(format!("query {}: measured tip path", q.index))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], dark.stroke_width(2)));
            }
            if let Some(g) = q.goal_xy {
                chart.draw_series(std::iter::once(Cross::new(xy(&g), 8, RED.stroke_width(3))))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()?;
        Ok(())
    }
}
