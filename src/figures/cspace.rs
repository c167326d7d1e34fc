//! `cspace.png`: the C-space grid as the thesis' fig. 4.7 shows it, q1 across, q2 up, in
//! degrees: obstacle cells, the roadmap's edges and nodes, each query's path, start and goal.

use plotters::coord::Shift;
use plotters::prelude::*;
use twolink_cspace::CSpace;
use twolink_kin::JointPos;

use super::{DrawResult, FONT, Figure, query_color};

/// One query on the C-space picture.
pub(crate) struct QueryMarks {
    /// The query's index.
    pub index: usize,
    /// Its start.
    pub start: JointPos,
    /// Its goal configuration, if it has one.
    pub goal: Option<JointPos>,
    /// Its path, if found.
    pub path: Option<Vec<JointPos>>,
}

pub(crate) struct CSpaceFigure<'a> {
    pub cspace: &'a CSpace,
    pub nodes: &'a [JointPos],
    pub edges: &'a [[u32; 2]],
    pub queries: Vec<QueryMarks>,
    pub title: String,
}

fn deg(q: JointPos) -> (f64, f64) {
    (q.q1.to_degrees(), q.q2.to_degrees())
}

impl Figure for CSpaceFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 860)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let cs = self.cspace;
        let lim = cs.limits();
        let [n1, n2] = cs.shape();
        let step = cs.resolution_rad().to_degrees();
        let (lo1, lo2) = (lim.lo.q1.to_degrees(), lim.lo.q2.to_degrees());
        let x = (lo1 - step / 2.0)..(lo1 + (n1 as f64 - 0.5) * step);
        let y = (lo2 - step / 2.0)..(lo2 + (n2 as f64 - 0.5) * step);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x, y)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("q1 (deg)")
            .y_desc("q2 (deg)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .draw()?;
        // obstacle cells as runs along q2, one rectangle per run
        let grey = RGBColor(90, 90, 90).filled();
        let mut rects = Vec::new();
        for i in 0..n1 {
            let mut j = 0;
            while j < n2 {
                if cs.is_free_cell(i, j) {
                    j += 1;
                    continue;
                }
                let j0 = j;
                while j < n2 && !cs.is_free_cell(i, j) {
                    j += 1;
                }
                let x0 = lo1 + (i as f64 - 0.5) * step;
                let y0 = lo2 + (j0 as f64 - 0.5) * step;
                let y1 = lo2 + (j as f64 - 0.5) * step;
                rects.push(Rectangle::new([(x0, y0), (x0 + step, y1)], grey));
            }
        }
        chart
            .draw_series(rects)?
            .label("obstacle cells")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], grey));
        // roadmap
        let edge_style = RGBColor(150, 180, 220).stroke_width(1);
        chart.draw_series(self.edges.iter().filter_map(|&[a, b]| {
            let (a, b) = (self.nodes.get(a as usize)?, self.nodes.get(b as usize)?);
            Some(PathElement::new(vec![deg(*a), deg(*b)], edge_style))
        }))?;
        if !self.nodes.is_empty() {
            let node_style = RGBColor(60, 90, 160).filled();
            chart
                .draw_series(self.nodes.iter().map(|q| Circle::new(deg(*q), 2, node_style)))?
                .label(format!("roadmap: {} nodes, {} edges", self.nodes.len(), self.edges.len()))
                .legend(move |(x, y)| Circle::new((x + 7, y), 3, node_style));
        }
        // paths, starts and goals
        for m in &self.queries {
            let color = query_color(m.index);
            if let Some(path) = &m.path {
                chart
                    .draw_series(LineSeries::new(path.iter().map(|q| deg(*q)), color.stroke_width(3)))?
                    .label(format!("query {} path", m.index))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(3)));
                chart.draw_series(path.iter().map(|q| Circle::new(deg(*q), 4, color.filled())))?;
            }
            chart.draw_series(std::iter::once(Circle::new(deg(m.start), 7, GREEN.mix(0.9).filled())))?;
            chart.draw_series(std::iter::once(Circle::new(deg(m.start), 7, color.stroke_width(2))))?;
            if let Some(g) = m.goal {
                chart.draw_series(std::iter::once(Cross::new(deg(g), 8, RED.stroke_width(3))))?;
            }
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 7, y), 5, GREEN.filled()));
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("goal")
            .legend(|(x, y)| Cross::new((x + 7, y), 5, RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()?;
        Ok(())
    }
}
