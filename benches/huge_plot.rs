//! Draws the huge-mesh sweep: wall time and peak memory per triangle against triangle
//! count, both on log scales, one line per run, from the CSV that `scripts/bench-huge`
//! writes. Usage: `cargo bench --bench huge_plot -- IN.csv OUT.svg`. SVG, so the labels
//! need no font files on the machine.

use plotters::prelude::*;

/// One measured run: its label, triangles, wall seconds, peak bytes per triangle.
struct Point {
    run: String,
    triangles: f64,
    wall: f64,
    bytes: f64,
}

/// The runs' colours, in the order the CSV first names them.
const COLOURS: [RGBColor; 7] = [
    RGBColor(200, 30, 45),
    RGBColor(230, 140, 20),
    RGBColor(30, 90, 200),
    RGBColor(90, 170, 230),
    RGBColor(20, 140, 60),
    RGBColor(130, 60, 170),
    RGBColor(90, 90, 90),
];

/// What a panel draws of a point.
type Value = dyn Fn(&Point) -> f64;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: huge_plot IN.csv OUT.svg");
        std::process::exit(2);
    };
    // Columns as scripts/bench-huge writes them: triangles 1, run 2 (quoted: it holds
    // commas), wall 10, bytes per triangle 12. Refused runs leave their numbers empty.
    let mut points = Vec::new();
    for record in csv::Reader::from_path(input)?.records() {
        let f = record?;
        let number = |i: usize| f.get(i)?.trim().parse::<f64>().ok().filter(|v| *v > 0.0);
        let (Some(run), Some(triangles), Some(wall), Some(bytes)) =
            (f.get(2), number(1), number(10), number(12))
        else {
            continue;
        };
        points.push(Point { run: run.to_string(), triangles, wall, bytes });
    }
    let mut runs: Vec<&str> = Vec::new();
    for p in &points {
        if !runs.contains(&p.run.as_str()) {
            runs.push(&p.run);
        }
    }
    let span = |v: &Value| {
        let (lo, hi) = points.iter().map(v).fold((f64::MAX, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
        (lo / 1.5)..(hi * 1.5)
    };
    let root = SVGBackend::new(output, (1100, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let charts: [(&str, &str, &Value); 2] = [
        ("wall time, load to written image (2 threads)", "seconds", &|p| p.wall),
        ("peak resident memory per triangle", "bytes / triangle", &|p| p.bytes),
    ];
    for (panel, (caption, unit, value)) in panels.iter().zip(charts) {
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(span(&|p| p.triangles).log_scale(), span(value).log_scale())?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_labels(5)
            .y_labels(8)
            .x_desc("triangles")
            .y_desc(unit)
            .x_label_formatter(&|t| format!("{:.0} M", t / 1e6))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()?;
        for (k, run) in runs.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let line: Vec<(f64, f64)> =
                points.iter().filter(|p| p.run == *run).map(|p| (p.triangles, value(p))).collect();
            chart
                .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?
                .label(*run)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
            chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
        }
        // One legend, in the first panel: the colours are the same in both.
        if unit != "seconds" {
            continue;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", 11))
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()?;
    }
    root.present()?;
    Ok(())
}
