//! Draws the scaling benchmark: time per ray against triangle count (log scale), for
//! Embree and the in-house BVH, primary and diffuse rays, from the CSV that
//! `scripts/bench-scaling` writes. Usage: `cargo bench --bench scaling_plot -- IN.csv OUT.svg`.
//! SVG, so the labels need no font files on the machine.

use plotters::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: scaling_plot IN.csv OUT.svg");
        std::process::exit(2);
    };
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(input)?
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap_or(f64::NAN)).collect())
        .collect();
    let max_ns = rows.iter().flat_map(|r| r[1..5].iter().copied()).fold(0.0, f64::max) * 1.15;
    let (lo, hi) = (rows.first().map_or(1e3, |r| r[0]) / 1.5, rows.last().map_or(1e7, |r| r[0]) * 1.5);
    let root = SVGBackend::new(output, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("ray2: time per ray against triangle count (2 threads)", ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..max_ns)?;
    chart.configure_mesh().x_desc("triangles").y_desc("ns per ray (wall)").draw()?;
    let series = [
        (1, "Embree, primary", BLUE),
        (2, "BVH, primary", RED),
        (3, "Embree, diffuse", CYAN),
        (4, "BVH, diffuse", MAGENTA),
    ];
    for (col, name, colour) in series {
        let points: Vec<(f64, f64)> = rows.iter().map(|r| (r[0], r[col])).collect();
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
    }
    chart.configure_series_labels().border_style(BLACK).background_style(WHITE.mix(0.8)).draw()?;
    root.present()?;
    Ok(())
}
