//! Log-log charts of cost against error, one or more panels side by side sharing the x axis,
//! drawn to PNG with an embedded font (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

/// One measured curve: points of (x, one y per panel).
pub struct Series<const N: usize = 3> {
    pub label: String,
    /// Series of a group share a colour.
    pub group: String,
    /// Series of a style share a marker.
    pub style: &'static str,
    pub points: Vec<(f64, [f64; N])>,
}

pub struct Chart<const N: usize = 3> {
    pub title: &'static str,
    pub x_label: &'static str,
    pub panels: [&'static str; N],
    pub series: Vec<Series<N>>,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

static FONT: Once = Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        // The bytes are a valid TrueType font, so registering cannot fail.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Spans a log axis over the values, padded by a fraction of a decade.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return 0.1..10.0;
    }
    lo / 1.5..(hi * 1.5).max(lo * 2.0)
}

/// Axis numbers without trailing zeros, thousands and millions shortened.
fn short(v: f64) -> String {
    let trim = |x: f64| {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    match v.abs() {
        a if a >= 1e6 => format!("{}M", trim(v / 1e6)),
        a if a >= 1e3 => format!("{}k", trim(v / 1e3)),
        _ => trim(v),
    }
}

impl<const N: usize> Chart<N> {
    pub fn draw(&self, path: &Path) -> Result<(), String> {
        register_font();
        let err = |e: &dyn std::fmt::Display| format!("chart {}: {e}", path.display());
        // 600 px a panel, but no narrower than a legend of several series needs.
        let width = (600 * N as u32).max(1000);
        let root = BitMapBackend::new(path, (width, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root.titled(self.title, ("sans-serif", 26)).map_err(|e| err(&e))?;
        let groups: Vec<&String> = self.series.iter().map(|s| &s.group).fold(Vec::new(), |mut g, x| {
            if !g.contains(&x) {
                g.push(x);
            }
            g
        });
        let styles: Vec<&str> = self.series.iter().map(|s| s.style).fold(Vec::new(), |mut g, x| {
            if !g.contains(&x) {
                g.push(x);
            }
            g
        });
        let x_range = log_range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
        for (panel, area) in root.split_evenly((1, N)).iter().enumerate() {
            let y_range = log_range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.1[panel])));
            let mut chart = ChartBuilder::on(area)
                .caption(self.panels[panel], ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(70)
                .build_cartesian_2d(x_range.clone().log_scale(), y_range.log_scale())
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(self.x_label)
                .x_label_formatter(&|v| short(*v))
                .y_label_formatter(&|v| short(*v))
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| err(&e))?;
            for s in &self.series {
                let colour = COLOURS[groups.iter().position(|g| **g == s.group).unwrap_or(0) % COLOURS.len()];
                let marker = styles.iter().position(|m| *m == s.style).unwrap_or(0);
                let mut points: Vec<(f64, f64)> =
                    s.points.iter().map(|p| (p.0, p.1[panel])).filter(|p| p.1.is_finite() && p.1 > 0.0).collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                let line =
                    chart.draw_series(LineSeries::new(points.clone(), colour.stroke_width(2))).map_err(|e| err(&e))?;
                if panel == 0 {
                    line.label(&s.label).legend(move |(x, y)| {
                        let line = PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2));
                        let centre = (x + 12, y);
                        let mark: DynElement<'static, BitMapBackend, (i32, i32)> = match marker {
                            0 => Circle::new(centre, 5, colour.filled()).into_dyn(),
                            1 => TriangleMarker::new(centre, 7, colour.filled()).into_dyn(),
                            _ => Cross::new(centre, 6, colour.stroke_width(3)).into_dyn(),
                        };
                        EmptyElement::at((0, 0)) + line + mark
                    });
                }
                let style = colour.filled();
                match marker {
                    0 => chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, style))),
                    1 => chart.draw_series(points.iter().map(|&p| TriangleMarker::new(p, 7, style))),
                    _ => chart.draw_series(points.iter().map(|&p| Cross::new(p, 7, colour.stroke_width(3)))),
                }
                .map_err(|e| err(&e))?;
            }
            if panel == 0 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 13))
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))
    }
}
