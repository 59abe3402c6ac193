//! SVG plots of a scenario (plotters, pure Rust): paths of every run
//! overlaid, errors against the multibody over time, headings; for
//! kinetostatic scenarios r1/r2 against d and against γ, each model's curve
//! with the multibody's measured points.

use super::JobOutput;
use crate::error::Error;
use crate::scenario::RunId;
use crate::state::State;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::{CoordTranslate, Shift};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// A run's colour, the same in every plot and log ([`RunId::colour`]).
fn colour(run: RunId) -> RGBColor {
    let [r, g, b] = run.colour();
    RGBColor(r, g, b)
}

/// The colour of the run a name names (a kinetostatic model's curve).
fn named_colour(name: &str) -> RGBColor {
    let [r, g, b] = crate::scenario::run_colour(name);
    RGBColor(r, g, b)
}

/// One line of a chart.
#[derive(Clone)]
struct Line {
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
    /// How it is drawn.
    stroke: Stroke,
}

/// How a [`Line`] is drawn: one quantity per line style, a run per colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stroke {
    /// A solid line (r1, and every quantity with no partner).
    Solid,
    /// A dashed line (r2, beside r1 in the same colour).
    Dashed,
    /// Markers at the points (measured equilibria).
    Markers,
    /// A translucent band: the points run along its upper edge and back
    /// along its lower one (a spread over start phases).
    Band,
}

fn bounds(lines: &[Line], equal: bool) -> ((f64, f64), (f64, f64)) {
    let all = lines
        .iter()
        .flat_map(|l| &l.points)
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let span = (b - a).max(1e-9 * a.abs().max(1.0)).max(1e-12);
        (a - 0.05 * span, b + 0.05 * span)
    };
    let ((mut x0, mut x1), (mut y0, mut y1)) = (pad(x0, x1), pad(y0, y1));
    if equal {
        let span = (x1 - x0).max(y1 - y0);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        (x0, x1, y0, y1) = (
            cx - span / 2.0,
            cx + span / 2.0,
            cy - span / 2.0,
            cy + span / 2.0,
        );
    }
    ((x0, x1), (y0, y1))
}

/// The error of a plot that could not be drawn into `path`.
fn plot_error(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |e| Error::Io {
        file: path.display().to_string(),
        message: format!("plot: {e}"),
    }
}

/// Draws the series' legend at `position` and writes the file.
fn legend_and_write<'a, CT: CoordTranslate>(
    c: &mut ChartContext<'a, SVGBackend<'a>, CT>,
    root: &DrawingArea<SVGBackend<'a>, Shift>,
    position: SeriesLabelPosition,
    err: &dyn Fn(String) -> Error,
) -> Result<(), Error> {
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))
}

/// Draws `lines` into the SVG file `path`, written atomically.
fn chart(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    lines: &[Line],
    equal: bool,
) -> Result<(), Error> {
    crate::output::write_through(path, |temp| draw_chart(temp, title, axes, lines, equal))
}

/// An axis tick's label: the value to 6 decimals with trailing zeros dropped,
/// and never "-0" (a tick at −1e-17 is at zero).
fn tick(v: &f64) -> String {
    let rounded = (v * 1e6).round() / 1e6;
    format!("{}", if rounded == 0.0 { 0.0 } else { rounded })
}

/// Width of the legend column right of a chart's axes \[px\].
const LEGEND_WIDTH: u32 = 230;

/// Markers along a multibody line, so that it reads as the reference even
/// where a reduced model's line lies on it.
const MARKERS: usize = 24;

fn draw_chart(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    lines: &[Line],
    equal: bool,
) -> Result<(), Error> {
    let err = plot_error(path);
    let size = if equal {
        (720 + LEGEND_WIDTH, 720)
    } else {
        (900 + LEGEND_WIDTH, 520)
    };
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| err(e.to_string()))?;
    let (plot, legend) = root.split_horizontally(root.dim_in_pixel().0 - LEGEND_WIDTH);
    let ((x0, x1), (y0, y1)) = bounds(lines, equal);
    let mut c = ChartBuilder::on(&plot)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(e.to_string()))?;
    c.configure_mesh()
        .x_desc(axes.0)
        .y_desc(axes.1)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    // The multibody last, so that no reduced model's line hides it.
    // Bands first, under every line.
    let mut ordered: Vec<&Line> = lines.iter().collect();
    ordered.sort_by_key(|l| {
        (
            l.stroke != Stroke::Band,
            l.label.starts_with(&RunId::Multibody.name()),
        )
    });
    for l in &ordered {
        draw_line(&mut c, l).map_err(&err)?;
    }
    draw_legend(&legend, &ordered).map_err(&err)?;
    root.present().map_err(|e| err(e.to_string()))
}

/// Whether a line is a multibody's, drawn with [`MARKERS`] markers (in the
/// chart and in its legend).
fn marked(l: &Line) -> bool {
    l.label.starts_with(&RunId::Multibody.name())
        && matches!(l.stroke, Stroke::Solid | Stroke::Dashed)
}

/// One line in its stroke; a multibody's also with [`MARKERS`] markers.
fn draw_line<'a>(
    c: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    l: &Line,
) -> Result<(), String> {
    let style = ShapeStyle::from(l.colour).stroke_width(2);
    let finite: Vec<(f64, f64)> = l
        .points
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    match l.stroke {
        Stroke::Markers => c.draw_series(finite.iter().map(|&p| Circle::new(p, 4, style))),
        Stroke::Solid => c.draw_series(LineSeries::new(finite.iter().copied(), style)),
        Stroke::Dashed => c.draw_series(DashedLineSeries::new(finite.iter().copied(), 8, 5, style)),
        Stroke::Band => c.draw_series(std::iter::once(Polygon::new(
            finite.clone(),
            l.colour.mix(0.25).filled(),
        ))),
    }
    .map_err(e)?;
    if marked(l) {
        let every = (finite.len() / MARKERS).max(1);
        let marks = finite
            .iter()
            .step_by(every)
            .map(|&p| Circle::new(p, 3, style.filled()));
        c.draw_series(marks).map_err(e)?;
    }
    Ok(())
}

/// The legend, in its own column beside the axes: each line's stroke (and a
/// multibody's marker) and its label.
fn draw_legend(area: &DrawingArea<SVGBackend, Shift>, lines: &[&Line]) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    for (k, l) in lines.iter().rev().enumerate() {
        let y = 50 + 22 * k as i32;
        let line = ShapeStyle::from(l.colour).stroke_width(2);
        let sample = vec![(8, y), (36, y)];
        match l.stroke {
            Stroke::Markers => area.draw(&Circle::new((22, y), 4, line)),
            Stroke::Solid => area.draw(&PathElement::new(sample, line)),
            Stroke::Dashed => area.draw(&DashedPathElement::new(sample, 8, 4, line)),
            Stroke::Band => area.draw(&Rectangle::new(
                [(8, y - 6), (36, y + 6)],
                l.colour.mix(0.25).filled(),
            )),
        }
        .map_err(e)?;
        if marked(l) {
            area.draw(&Circle::new((22, y), 3, line.filled()))
                .map_err(e)?;
        }
        area.draw(&Text::new(l.label.clone(), (44, y - 7), font.clone()))
            .map_err(e)?;
    }
    Ok(())
}

/// One labelled set of points of a scatter plot, each point with its own tag.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// ((x, y), tag) with x, y > 0.
    pub points: Vec<((f64, f64), String)>,
}

/// A scatter plot with a logarithmic x axis and a linear y axis from 0: each
/// series in its own colour, each point tagged, and an optional labelled
/// horizontal reference line.
pub fn log_x_scatter(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    series: &[Series],
    line: Option<(&str, f64)>,
) -> Result<(), Error> {
    crate::output::write_through(path, |temp| {
        draw_log_x_scatter(temp, title, axes, series, line)
    })
}

fn draw_log_x_scatter(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    series: &[Series],
    line: Option<(&str, f64)>,
) -> Result<(), Error> {
    const PALETTE: [RGBColor; 6] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
    ];
    let err = plot_error(path);
    let usable = |p: &(f64, f64)| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite();
    let mut all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|(p, _)| *p))
        .filter(usable)
        .collect();
    if let Some((_, y)) = line {
        all.extend(all.first().map(|p| (p.0, y)));
    }
    let range = |f: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = all
            .iter()
            .map(f)
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        if all.is_empty() {
            (0.1, 10.0)
        } else {
            (lo / 1.6, hi * 1.6)
        }
    };
    let ((x0, x1), (_, y1)) = (range(|p| p.0), range(|p| p.1));
    let root = SVGBackend::new(path, (960, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut c = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        // Headroom above the highest point for the legend, so it hides none.
        .build_cartesian_2d((x0..x1).log_scale(), 0.0..y1)
        .map_err(|e| err(e.to_string()))?;
    c.configure_mesh()
        .x_desc(axes.0)
        .y_desc(axes.1)
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    if let Some((label, y)) = line {
        let grey = RGBColor(120, 120, 120);
        c.draw_series(LineSeries::new([(x0, y), (x1, y)], grey.stroke_width(1)))
            .map_err(|e| err(e.to_string()))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(1))
            });
    }
    for (s, colour) in series.iter().zip(PALETTE.iter().cycle()) {
        let colour = *colour;
        let style = ShapeStyle::from(colour).stroke_width(2);
        let points: Vec<&((f64, f64), String)> =
            s.points.iter().filter(|(p, _)| usable(p)).collect();
        let font = ("sans-serif", 11).into_font().color(&colour);
        c.draw_series(points.iter().map(|(p, tag)| {
            EmptyElement::at(*p)
                + Circle::new((0, 0), 5, style)
                + Text::new(tag.clone(), (6, -12), font.clone())
        }))
        .map_err(|e| err(e.to_string()))?
        .label(s.label.clone())
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, style));
    }
    legend_and_write(&mut c, &root, SeriesLabelPosition::UpperRight, &err)
}

/// A view of a dynamic job's runs, drawn whole and over the multibody's window.
struct View<'a> {
    /// File suffix.
    suffix: &'a str,
    /// What the title says it shows.
    what: &'a str,
    axes: (&'a str, &'a str),
    /// Equal scales on both axes.
    equal: bool,
    /// The point of a sample.
    point: &'a dyn Fn(&State) -> (f64, f64),
    /// With the multibody's spread over its start phases ([`phase_band`]).
    band: bool,
}

fn series(samples: &[State], f: impl Fn(&State) -> (f64, f64)) -> Vec<(f64, f64)> {
    samples.iter().map(f).collect()
}

/// Writes the plots of one job into `dir`; returns their file names.
pub fn scenario_plots(dir: &Path, o: &JobOutput) -> Result<Vec<String>, Error> {
    let name = o.job.stem();
    let mut files = Vec::new();
    let mut emit =
        |suffix: &str, title: String, axes: (&str, &str), lines: Vec<Line>, equal: bool| {
            if lines.iter().all(|l| l.points.is_empty()) {
                return Ok::<_, Error>(());
            }
            let file = format!("{name}-{suffix}.svg");
            chart(&dir.join(&file), &title, axes, &lines, equal)?;
            files.push(file);
            Ok(())
        };
    if o.report.kind == super::Kind::Dynamic {
        dynamic_plots(o, &mut emit)?;
    } else {
        static_plots(o, &mut emit)?;
    }
    Ok(files)
}

/// What draws one chart of a job: file suffix, title, axes, lines, equal scales.
type Emit<'a> = dyn FnMut(&str, String, (&str, &str), Vec<Line>, bool) -> Result<(), Error> + 'a;

/// A dynamic job's charts: paths and headings (and the multibody's window of
/// them), chapter 5's plan, errors against the multibody, the wheel radii.
fn dynamic_plots(o: &JobOutput, emit: &mut Emit) -> Result<(), Error> {
    path_and_heading_plots(o, emit)?;
    plan_plot(o, emit)?;
    if let Some(mb) = find(o, RunId::Multibody) {
        error_plot(o, mb, emit)?;
        radii_plot(o, emit)?;
    }
    Ok(())
}

/// The job's trajectory of run `id`.
fn find(o: &JobOutput, id: RunId) -> Option<&crate::run::Trajectory> {
    o.trajectories.iter().find(|t| t.run == id)
}

/// Every run's path and heading, with the phases' band, and again over the
/// multibody's window when it is much shorter than the reduced runs.
fn path_and_heading_plots(o: &JobOutput, emit: &mut Emit) -> Result<(), Error> {
    // A run's line over its samples up to `t_end`.
    let until = |t: &crate::run::Trajectory, f: &dyn Fn(&State) -> (f64, f64), t_end: f64| Line {
        label: t.run.name(),
        colour: colour(t.run),
        points: series(
            &t.samples[..t.samples.partition_point(|s| s.t <= t_end + 1e-9)],
            f,
        ),
        stroke: Stroke::Solid,
    };
    let line =
        |t: &crate::run::Trajectory, f: &dyn Fn(&State) -> (f64, f64)| until(t, f, f64::INFINITY);
    // The multibody's window, when it is much shorter than the reduced runs.
    let end = |t: &crate::run::Trajectory| t.samples.last().map_or(0.0, |s| s.t);
    let longest = o.trajectories.iter().map(end).fold(0.0, f64::max);
    let window = find(o, RunId::Multibody)
        .map(end)
        .filter(|&t| t < 0.8 * longest);
    let views = [
        View {
            suffix: "path",
            what: "paths of the shaft centre",
            axes: ("x [m]", "y [m]"),
            equal: true,
            point: &|s| (s.x, s.y),
            band: false,
        },
        View {
            suffix: "heading",
            what: "heading θ",
            axes: ("t [s]", "θ [rad]"),
            equal: false,
            point: &|s| (s.t, s.theta),
            band: true,
        },
    ];
    let band = phase_band(o);
    for v in views {
        let with_band = |mut lines: Vec<Line>| {
            lines.extend(band.iter().filter(|_| v.band).cloned());
            lines
        };
        let f = v.point;
        let lines = with_band(o.trajectories.iter().map(|t| line(t, f)).collect());
        let title = format!("{}: {}", o.report.name, v.what);
        emit(v.suffix, title, v.axes, lines, v.equal)?;
        if let Some(t_end) = window {
            let lines = with_band(o.trajectories.iter().map(|t| until(t, f, t_end)).collect());
            let title = format!(
                "{}: {}, the multibody's {t_end:.0} s",
                o.report.name, v.what
            );
            emit(
                &format!("{}-window", v.suffix),
                title,
                v.axes,
                lines,
                v.equal,
            )?;
        }
    }
    Ok(())
}

/// Chapter 5: the plan, the reduced model driving it, the multibody driving it.
fn plan_plot(o: &JobOutput, emit: &mut Emit) -> Result<(), Error> {
    if let (Some(plan), Some(reduced), Some(mb)) = (
        find(o, RunId::DERIVED_PERFECT),
        find(o, RunId::DERIVED),
        find(o, RunId::Multibody),
    ) {
        let lines = [
            (plan, "plan (derived on perfect steps)".to_string()),
            (reduced, RunId::DERIVED.name()),
            (mb, RunId::Multibody.name()),
        ]
        .into_iter()
        .map(|(t, label)| Line {
            label,
            colour: colour(t.run),
            points: series(&t.samples, |s| (s.x, s.y)),
            stroke: Stroke::Solid,
        })
        .collect();
        emit(
            "plan",
            format!(
                "{}: the plan, and derived and the multibody driving it open loop",
                o.report.name
            ),
            ("x [m]", "y [m]"),
            lines,
            true,
        )?;
    }
    Ok(())
}

/// Each run's position error against the multibody `mb`.
fn error_plot(o: &JobOutput, mb: &crate::run::Trajectory, emit: &mut Emit) -> Result<(), Error> {
    let errors = o
        .trajectories
        .iter()
        .filter(|t| t.run != RunId::Multibody)
        .map(|t| Line {
            label: format!("{} − multibody", t.run.name()),
            colour: colour(t.run),
            points: t
                .samples
                .iter()
                .zip(&mb.samples)
                .map(|(a, b)| (b.t, (a.x - b.x).hypot(a.y - b.y)))
                .collect(),
            stroke: Stroke::Solid,
        })
        .collect();
    emit(
        "error",
        format!("{}: position error against the multibody", o.report.name),
        ("t [s]", "|Δp| [m]"),
        errors,
        false,
    )
}

/// Each run's two wheel radii.
fn radii_plot(o: &JobOutput, emit: &mut Emit) -> Result<(), Error> {
    let mut radii = Vec::new();
    for t in &o.trajectories {
        for (wheel, f) in [
            ("r1", (|s: &State| s.r1) as fn(&State) -> f64),
            ("r2", |s: &State| s.r2),
        ] {
            radii.push(Line {
                label: format!("{} {wheel}", t.run.name()),
                colour: colour(t.run),
                points: series(&t.samples, |s| (s.t, f(s))),
                stroke: if wheel == "r1" {
                    Stroke::Solid
                } else {
                    Stroke::Dashed
                },
            });
        }
    }
    emit(
        "radii",
        format!("{}: wheel radii", o.report.name),
        ("t [s]", "r [m]"),
        radii,
        false,
    )
}

/// A kinetostatic job's charts: r1, r2 and the height against d and against
/// γ, each model's curve with the multibody's measured points.
fn static_plots(o: &JobOutput, emit: &mut Emit) -> Result<(), Error> {
    let measured = o.report.points.get(&RunId::Multibody.name());
    let multibody = |points: Vec<(f64, f64)>| Line {
        label: RunId::Multibody.name(),
        colour: colour(RunId::Multibody),
        points,
        stroke: Stroke::Markers,
    };
    // Over γ (Figs. 3.3–3.12): the exact solution at every d of the
    // scenario, the other models at its first d.
    let mut ds: Vec<f64> = o.curves.over_gamma.iter().map(|c| c.0).collect();
    ds.dedup();
    type Of = fn(&crate::run::StaticPoint) -> f64;
    let quantities: [(&str, Of); 3] =
        [("r1", |p| p.r1), ("r2", |p| p.r2), ("height", |p| p.height)];
    for (quantity, f) in quantities {
        let axis = format!("{quantity} [m]");
        let mut over_d: Vec<Line> = o
            .curves
            .over_d
            .iter()
            .map(|(model, pts)| Line {
                label: model.clone(),
                colour: named_colour(model),
                points: pts.iter().map(|p| (p.d, f(p))).collect(),
                stroke: Stroke::Solid,
            })
            .collect();
        let mut over_gamma = Vec::new();
        let exact_name = RunId::EXACT.name();
        for (k, (d, model, pts)) in o.curves.over_gamma.iter().enumerate() {
            let exact = *model == exact_name;
            if !exact && *d != ds[0] {
                continue;
            }
            let (r, g, b) = Palette99::pick(k).to_rgba().rgb();
            over_gamma.push(Line {
                label: format!("{model}, d = {d}"),
                colour: if exact && ds.len() > 1 {
                    RGBColor(r, g, b)
                } else {
                    named_colour(model)
                },
                points: pts.iter().map(|p| (p.gamma, f(p))).collect(),
                stroke: Stroke::Solid,
            });
        }
        if ds.len() > 1 && quantity != "height" {
            // Fig. 3.3: the γ effect, invisible on an axis spanning every d,
            // as each d's change from its value at γ = 0.
            let change = gamma_change(o, f);
            emit(
                &format!("{quantity}-change-gamma"),
                format!("{}: {quantity}(γ) − {quantity}(0) at each d", o.report.name),
                ("γ [rad]", &format!("Δ{quantity} [mm]")),
                change,
                false,
            )?;
        }
        if let Some(m) = measured {
            let at_rest = m.iter().filter(|p| p.gamma.abs() < 0.02);
            over_d.push(multibody(at_rest.map(|p| (p.d, f(p))).collect()));
            over_gamma.push(multibody(m.iter().map(|p| (p.gamma, f(p))).collect()));
        }
        let title = |against: &str| format!("{}: {quantity} against {against}", o.report.name);
        emit(
            &format!("{quantity}-d"),
            title("d at γ = 0"),
            ("d [m]", &axis),
            over_d,
            false,
        )?;
        emit(
            &format!("{quantity}-gamma"),
            title("γ"),
            ("γ [rad]", &axis),
            over_gamma,
            false,
        )?;
    }
    Ok(())
}

/// The multibody's heading over an ensemble's start phases as a band, min to
/// max at each sample time (None without an ensemble).
fn phase_band(o: &JobOutput) -> Option<Line> {
    let first = o.trajectories.iter().find(|t| t.run == RunId::Multibody)?;
    let members: Vec<&[State]> = std::iter::once(first.samples.as_slice())
        .chain(o.ensemble.iter().map(Vec::as_slice))
        .collect();
    if members.len() < 2 {
        return None;
    }
    let n = members.iter().map(|m| m.len()).min().unwrap_or(0);
    let at = |k: usize| members.iter().map(move |m| m[k].theta);
    let upper = (0..n).map(|k| (members[0][k].t, at(k).fold(f64::NEG_INFINITY, f64::max)));
    let lower = (0..n)
        .rev()
        .map(|k| (members[0][k].t, at(k).fold(f64::INFINITY, f64::min)));
    Some(Line {
        label: format!("multibody, {} phases' range", members.len()),
        colour: colour(RunId::Multibody),
        points: upper.chain(lower).collect(),
        stroke: Stroke::Band,
    })
}

/// The exact model's curves over γ, each as its change from its value at the
/// γ nearest 0 \[mm\], one line per d.
fn gamma_change(o: &JobOutput, f: fn(&crate::run::StaticPoint) -> f64) -> Vec<Line> {
    let name = RunId::EXACT.name();
    let exact = o.curves.over_gamma.iter().filter(|c| c.1 == name);
    exact
        .enumerate()
        .map(|(k, (d, _, pts))| {
            let rest = pts
                .iter()
                .min_by(|a, b| a.gamma.abs().total_cmp(&b.gamma.abs()));
            let at_rest = rest.map_or(f64::NAN, f);
            let (r, g, b) = Palette99::pick(k).to_rgba().rgb();
            Line {
                label: format!("exact, d = {d}"),
                colour: RGBColor(r, g, b),
                points: pts
                    .iter()
                    .map(|p| (p.gamma, 1000.0 * (f(p) - at_rest)))
                    .collect(),
                stroke: Stroke::Solid,
            }
        })
        .collect()
}

/// Draws a validity map as a heatmap into `dir/<map stem>.svg`: one cell per
/// grid case, its colour the verdict (darker the larger the error, up to 50 %),
/// its text the error and the verdict. Returns the file name.
pub fn validity_map(dir: &Path, m: &super::findings::ValidityMap) -> Result<String, Error> {
    let file = format!("{}.svg", m.stem());
    crate::output::write_through(&dir.join(&file), |temp| draw_validity_map(temp, m))?;
    Ok(file)
}

/// A cell's fill: green for PASS, vermilion for FAIL, grey for DIVERGED, sky
/// blue for INCONCLUSIVE,
/// mixed from white by the error's share of 50 %.
fn verdict_fill(value: f64, verdict: super::compare::Verdict) -> RGBColor {
    use super::compare::Verdict;
    let full = match verdict {
        Verdict::Pass => (0.0, 158.0, 115.0),
        Verdict::Fail => (213.0, 94.0, 0.0),
        Verdict::Diverged => (120.0, 120.0, 120.0),
        Verdict::Inconclusive => (86.0, 180.0, 233.0),
    };
    let share = if value.is_finite() {
        0.25 + 0.75 * (value.abs() / 0.5).min(1.0)
    } else {
        1.0
    };
    let mix = |c: f64| (255.0 + (c - 255.0) * share) as u8;
    RGBColor(mix(full.0), mix(full.1), mix(full.2))
}

fn draw_validity_map(path: &Path, m: &super::findings::ValidityMap) -> Result<(), Error> {
    let err = plot_error(path);
    let (rows, columns) = (&m.rows.1, &m.columns.1);
    let (nr, nc) = (rows.len(), columns.len());
    let width = (160 + 120 * nc as u32).max(560);
    let height = 180 + 70 * nr as u32;
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    // The chart above, the key to its lines in the last 40 pixels.
    let (area, foot) = root.split_vertically(height - 40);
    let fixed: Vec<String> = m.fixed.iter().map(|(a, v)| format!("{a} = {v}")).collect();
    let title = format!(
        "{}: derived's {} against the multibody{}{}",
        m.scenario,
        m.metric.name(),
        if fixed.is_empty() { "" } else { ", " },
        fixed.join(", ")
    );
    // Cell (r, c) spans [c, c + 1] × [r, r + 1]; ticks every half cell, the
    // centres labelled with the axis values.
    let mut c = ChartBuilder::on(&area)
        .caption(title, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..nc as f64, 0.0..nr as f64)
        .map_err(|e| err(e.to_string()))?;
    let label = |values: &[f64], x: f64| {
        let i = x.floor();
        if (x - i - 0.5).abs() < 1e-9 {
            values.get(i as usize).map_or(String::new(), f64::to_string)
        } else {
            String::new()
        }
    };
    c.configure_mesh()
        .disable_mesh()
        .x_desc(super::findings::axis_label(&m.columns.0))
        .y_desc(super::findings::axis_label(&m.rows.0))
        .x_labels(2 * nc + 1)
        .y_labels(2 * nr + 1)
        .x_label_formatter(&|x| label(columns, *x))
        .y_label_formatter(&|y| label(rows, *y))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let cells = m.cells.iter().enumerate().flat_map(|(r, row)| {
        row.iter()
            .enumerate()
            .filter_map(move |(col, cell)| cell.map(|x| (r as f64, col as f64, x)))
    });
    for (r, col, (value, verdict)) in cells {
        let fill = verdict_fill(value, verdict);
        let rectangle = Rectangle::new([(col, r), (col + 1.0, r + 1.0)], fill.filled());
        c.draw_series([rectangle]).map_err(|e| err(e.to_string()))?;
        // The error above the verdict, both centred in the cell.
        let font = ("sans-serif", 13)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let centre = (col + 0.5, r + 0.5);
        let value = if value.is_finite() {
            format!("{:.1} %", 100.0 * value)
        } else {
            "–".to_string()
        };
        let mark = if m.is_reference_limited(r as usize, col as usize) {
            " ‡"
        } else {
            ""
        };
        let lines = [(value, -8), (format!("{}{mark}", verdict.as_str()), 8)];
        for (text, dy) in lines {
            c.draw_series([EmptyElement::at(centre) + Text::new(text, (0, dy), font.clone())])
                .map_err(|e| err(e.to_string()))?;
        }
    }
    let keys = [
        draw_verdict_edges(&mut c, m).map_err(&err)?,
        draw_contours(&mut c, m).map_err(&err)?,
    ];
    let font = ("sans-serif", 12).into_font().color(&BLACK);
    for (key, y) in keys.into_iter().zip([4, 20]) {
        foot.draw(&Text::new(key, (12, y), font.clone()))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}

/// The map's verdict boundary, drawn along the cell edges between
/// neighbours that differ: black where PASS ends, dark vermilion where FAIL (or
/// DIVERGED) begins, the INCONCLUSIVE band between them; returns its key.
fn draw_verdict_edges<'a>(
    c: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    m: &super::findings::ValidityMap,
) -> Result<String, String> {
    use super::compare::Verdict;
    let verdicts: Vec<Vec<Option<Verdict>>> = m
        .cells
        .iter()
        .map(|row| row.iter().map(|cell| cell.map(|(_, v)| v)).collect())
        .collect();
    let fails = |v: &Verdict| matches!(v, Verdict::Fail | Verdict::Diverged);
    let passes = |v: &Verdict| *v == Verdict::Pass;
    let pass_edges = super::contour::edges(&verdicts, |a, b| passes(a) != passes(b));
    let fail_edges = super::contour::edges(&verdicts, |a, b| fails(a) != fails(b));
    // Darker than a FAIL cell's fill, so it shows along it.
    let dark_vermilion = RGBColor(128, 40, 0);
    for (edges, colour) in [(&fail_edges, dark_vermilion), (&pass_edges, BLACK)] {
        let lines = edges
            .iter()
            .map(|&(a, b)| PathElement::new(vec![a, b], colour.stroke_width(4)));
        c.draw_series(lines).map_err(|e| e.to_string())?;
    }
    let key = match (pass_edges.is_empty(), fail_edges.is_empty()) {
        (true, true) => "No verdict boundary inside the map".to_string(),
        _ => "Solid: the verdict boundary (black: PASS ends; dark red: FAIL begins)".to_string(),
    };
    Ok(if m.reference_limited.iter().flatten().any(|&l| l) {
        format!("{key}; ‡ reference-limited: the engines differ by > ⅓ of the tolerance")
    } else {
        key
    })
}

/// The map's error field's contours at 5 %, 10 % and the claim's tolerance
/// ([`super::contour`]), so that a reader who needs a tighter model sees
/// where it holds; returns the key to them, naming the levels not crossed.
fn draw_contours<'a>(
    c: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    m: &super::findings::ValidityMap,
) -> Result<String, String> {
    let field: Vec<Vec<Option<f64>>> = m
        .cells
        .iter()
        .map(|row| {
            let finite =
                |cell: &Option<(f64, _)>| cell.map(|(v, _)| v.abs()).filter(|v| v.is_finite());
            row.iter().map(finite).collect()
        })
        .collect();
    let mut levels = vec![(0.05, "5 %".to_string()), (0.10, "10 %".into())];
    if let Some(t) = m
        .tolerance
        .filter(|t| levels.iter().all(|l| (l.0 - t).abs() > 1e-9))
    {
        levels.push((t, format!("{:.0} % (tolerance)", 100.0 * t)));
    }
    let (mut names, mut unreached) = (Vec::new(), Vec::new());
    for (k, (level, name)) in levels.into_iter().enumerate() {
        let width = k as u32 + 1;
        let style = BLACK.stroke_width(width);
        let segments = super::contour::segments(&field, level);
        if segments.is_empty() {
            unreached.push(name.clone());
        }
        names.push(name);
        let paths = segments
            .into_iter()
            .map(|(a, b)| DashedPathElement::new([a, b], 2 + 2 * width, 3, style));
        c.draw_series(paths).map_err(|e| e.to_string())?;
    }
    let mut key = format!("Contours, thin to thick: {}", names.join(", "));
    if !unreached.is_empty() {
        key += &format!("; not crossed: {}", unreached.join(", "));
    }
    Ok(key)
}

/// Draws the multibody's heading change as a share of derived's, one bar per
/// constant-d run, beside a line at 100 %, into `dir/turning.svg`.
pub fn turning_chart(dir: &Path, ratios: &[(String, f64)]) -> Result<String, Error> {
    let file = super::findings::TURNING_CHART;
    crate::output::write_through(&dir.join(file), |temp| draw_turning(temp, ratios))?;
    Ok(file.into())
}

/// A bar chart's y labels: bar k's name at y = k, nothing between.
fn bar_label<'a>(names: &'a [&'a str]) -> impl Fn(&f64) -> String + 'a {
    move |y: &f64| {
        let k = y.round() as usize;
        let at_centre = (y - y.round()).abs() < 1e-6 && *y >= 0.0;
        at_centre
            .then(|| names.get(k).map(|n| n.to_string()))
            .flatten()
            .unwrap_or_default()
    }
}

fn draw_turning(path: &Path, ratios: &[(String, f64)]) -> Result<(), Error> {
    let err = plot_error(path);
    let e = |x: DrawingAreaErrorKind<_>| err(x.to_string());
    let n = ratios.len();
    let root = SVGBackend::new(path, (900, 80 + 22 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let top = ratios.iter().map(|r| r.1).fold(1.2, f64::max) * 105.0;
    let names: Vec<&str> = ratios.iter().map(|r| r.0.as_str()).collect();
    let label = bar_label(&names);
    let mut c = ChartBuilder::on(&root)
        .caption(
            "the multibody's heading change as a share of derived's, per constant-d run",
            ("sans-serif", 16),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(340)
        .build_cartesian_2d(0.0..top, -0.5..n as f64 - 0.5)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("share [%]")
        .y_labels(2 * n + 1)
        .y_label_formatter(&label)
        .disable_y_mesh()
        .draw()
        .map_err(e)?;
    let bar = |(k, r): (usize, &(String, f64))| {
        let fill = if r.1 < 1.0 {
            colour(RunId::Multibody)
        } else {
            colour(RunId::DERIVED)
        };
        let y = k as f64;
        Rectangle::new([(0.0, y - 0.35), (100.0 * r.1, y + 0.35)], fill.filled())
    };
    c.draw_series(ratios.iter().enumerate().map(bar))
        .map_err(e)?;
    let reference = [(100.0, -0.5), (100.0, n as f64 - 0.5)];
    c.draw_series(DashedLineSeries::new(
        reference,
        6,
        4,
        BLACK.stroke_width(1),
    ))
    .map_err(e)?;
    root.present().map_err(e)
}

/// The ledger's bar chart: each assumption's factor − 1 \[%\] at the
/// operating point and, when found, at the validity boundary.
pub fn ledger_chart(dir: &Path, bars: &[(String, f64, Option<f64>)]) -> Result<String, Error> {
    let file = super::ledger::LEDGER_CHART;
    crate::output::write_through(&dir.join(file), |temp| draw_ledger(temp, bars))?;
    Ok(file.into())
}

fn draw_ledger(path: &Path, bars: &[(String, f64, Option<f64>)]) -> Result<(), Error> {
    let err = plot_error(path);
    let e = |x: DrawingAreaErrorKind<_>| err(x.to_string());
    let n = bars.len();
    let root = SVGBackend::new(path, (1000, 100 + 34 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let values = bars.iter().flat_map(|b| [b.1].into_iter().chain(b.2));
    let span = values
        .filter(|v| v.is_finite())
        .fold(0.05f64, |m, v| m.max(v.abs()))
        * 110.0;
    let names: Vec<&str> = bars.iter().map(|b| b.0.as_str()).collect();
    let label = bar_label(&names);
    let mut c = ChartBuilder::on(&root)
        .caption(
            "derived's heading over the multibody's, by assumption: factor − 1 (blue: the operating point; orange: the validity boundary)",
            ("sans-serif", 15),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(470)
        .build_cartesian_2d(-span..span, -0.5..n as f64 - 0.5)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("factor − 1 [%]")
        .y_labels(2 * n + 1)
        .y_label_formatter(&label)
        .disable_y_mesh()
        .draw()
        .map_err(e)?;
    let rect = |y: f64, v: f64, fill: RGBColor| {
        Rectangle::new([(0.0, y), (100.0 * v, y + 0.3)], fill.filled())
    };
    let operating_point = bars
        .iter()
        .enumerate()
        .filter(|(_, b)| b.1.is_finite())
        .map(|(k, b)| rect(k as f64 - 0.32, b.1, colour(RunId::DERIVED)));
    c.draw_series(operating_point).map_err(e)?;
    let boundary = bars
        .iter()
        .enumerate()
        .filter_map(|(k, b)| b.2.filter(|v| v.is_finite()).map(|v| (k, v)))
        .map(|(k, v)| rect(k as f64 + 0.02, v, colour(RunId::Multibody)));
    c.draw_series(boundary).map_err(e)?;
    root.present().map_err(e)
}

/// Draws a boundary's error against its axis, the phases' range and the claim's
/// bound, into `dir`; returns the file name.
pub fn boundary_plot(dir: &Path, b: &super::envelope::BoundaryFinding) -> Result<String, Error> {
    let (points, bound) = b.errors();
    let verdict = |x: f64| {
        b.envelope
            .probe(x)
            .map_or(String::new(), |p| p.judgement.verdict.as_str().to_string())
    };
    let series = |label: &str, f: fn(&(f64, f64, f64, f64)) -> f64| Series {
        label: label.into(),
        points: points.iter().map(|p| ((p.0, f(p)), verdict(p.0))).collect(),
    };
    let file = b.plot();
    log_x_scatter(
        &dir.join(&file),
        &format!("{}: {} along {}", b.scenario, b.claim, b.envelope.axis),
        (&b.envelope.axis, "error (relative)"),
        &[
            series("mean over the phases", |p| p.1),
            series("smallest phase", |p| p.2),
            series("largest phase", |p| p.3),
        ],
        Some(("the claim's bound", bound)),
    )?;
    Ok(file)
}

/// Both engines against the closed forms ([`super::closed_forms`]): per
/// metric Rapier's and MuJoCo's value \[%\] on a log axis, each row's bound
/// marked; returns the file name.
pub fn closed_form_chart(
    dir: &Path,
    rows: &[super::closed_forms::ClosedFormFinding],
) -> Result<String, Error> {
    let file = super::closed_forms::CLOSED_FORM_CHART;
    crate::output::write_through(&dir.join(file), |temp| draw_closed_forms(temp, rows))?;
    Ok(file.into())
}

fn draw_closed_forms(
    path: &Path,
    rows: &[super::closed_forms::ClosedFormFinding],
) -> Result<(), Error> {
    let err = plot_error(path);
    let e = |x: DrawingAreaErrorKind<_>| err(x.to_string());
    let n = rows.len();
    let root = SVGBackend::new(path, (1000, 90 + 30 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    // Percent, on a log axis from 0.01 % to above the largest value or bound.
    let floor = 0.01;
    let values = rows
        .iter()
        .flat_map(|r| [r.rapier, r.bound].into_iter().chain(r.mujoco));
    let top = values.filter(|v| v.is_finite()).fold(0.01f64, f64::max) * 100.0 * 2.0;
    let labels: Vec<String> = rows.iter().map(|r| r.label()).collect();
    let names: Vec<&str> = labels.iter().map(String::as_str).collect();
    let label = bar_label(&names);
    let mut c = ChartBuilder::on(&root)
        .caption(
            "against the closed forms: Rapier (orange) and MuJoCo (purple), each row's bound a black tick",
            ("sans-serif", 15),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(420)
        .build_cartesian_2d((floor..top).log_scale(), -0.5..n as f64 - 0.5)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("error [%], log scale")
        .y_labels(2 * n + 1)
        .y_label_formatter(&label)
        .disable_y_mesh()
        .draw()
        .map_err(e)?;
    let bar = |y: f64, v: f64, fill: RGBColor| {
        let end = (100.0 * v).clamp(floor, top);
        Rectangle::new([(floor, y), (end, y + 0.3)], fill.filled())
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    let rapier = rows.iter().enumerate().filter_map(|(k, r)| {
        finite(r.rapier).map(|v| bar(k as f64 - 0.32, v, colour(RunId::Multibody)))
    });
    c.draw_series(rapier).map_err(e)?;
    let mujoco = rows.iter().enumerate().filter_map(|(k, r)| {
        r.mujoco
            .and_then(finite)
            .map(|v| bar(k as f64 + 0.02, v, colour(RunId::MuJoCo)))
    });
    c.draw_series(mujoco).map_err(e)?;
    let ticks = rows.iter().enumerate().map(|(k, r)| {
        let x = 100.0 * r.bound;
        let y = k as f64;
        PathElement::new(vec![(x, y - 0.42), (x, y + 0.42)], BLACK.stroke_width(2))
    });
    c.draw_series(ticks).map_err(e)?;
    root.present().map_err(e)
}

#[cfg(test)]
mod test {
    #[test]
    fn ticks_never_read_minus_zero() {
        assert_eq!(super::tick(&-1e-17), "0");
        assert_eq!(super::tick(&-0.0), "0");
        assert_eq!(super::tick(&-0.4), "-0.4");
        assert_eq!(super::tick(&(0.1 + 0.2)), "0.3");
        assert_eq!(super::tick(&120.0), "120");
    }
}
