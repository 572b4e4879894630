//! The charts' tick labels and a panel figure drawn to files.

use ntnsim_experiment::plot::panels::{LegendEntry, Panels, save_panels};
use ntnsim_experiment::plot::{Chart, PALETTE, Series, tick};

#[test]
fn ticks_read_as_a_person_writes_them() {
    // 2e9 → "2·10⁹"; 1e10 → "10¹⁰"; 5e-4 → "5·10⁻⁴"; 2.5e6 → "2.5·10⁶".
    assert_eq!(tick(2e9), "2·10⁹");
    assert_eq!(tick(1e10), "10¹⁰");
    assert_eq!(tick(5e-4), "5·10⁻⁴");
    assert_eq!(tick(2.5e6), "2.5·10⁶");
    assert_eq!(tick(-3e5), "-3·10⁵");
    // Plain numbers keep at most four decimals, with no trailing zeros.
    assert_eq!(tick(0.15000000000000002), "0.15");
    assert_eq!(tick(14.0), "14");
    assert_eq!(tick(0.0), "0");
    assert_eq!(tick(-0.00001), "-1·10⁻⁵");
}

#[test]
fn a_panel_figure_is_written_as_png_and_svg() {
    let dir = tempfile::tempdir().expect("a folder");
    let panel = |title: &str| Chart {
        title: title.into(),
        x_label: "x".into(),
        y_label: "y".into(),
        x_range: (0.0, 2e9),
        y_range: (0.0, 1.0),
        series: vec![Series {
            label: String::new(),
            points: vec![(0.0, 0.2), (2e9, 0.8)],
            color: PALETTE[0],
            width: 2,
            error_bars: vec![(2e9, 0.7, 0.9)],
            dashed: false,
        }],
        square: false,
    };
    let p = Panels {
        title: "two panels".into(),
        panels: vec![panel("a"), panel("b")],
        columns: 2,
        legend: vec![LegendEntry {
            label: "line".into(),
            color: PALETTE[0],
            dashed: true,
        }],
    };
    let stem = dir.path().join("fig");
    save_panels(&p, &stem).expect("drawn");
    let png = std::fs::read(dir.path().join("fig.png")).expect("a PNG");
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).expect("an SVG");
    // The ticks are the readable ones and the legend is drawn once, beside the panels.
    assert!(svg.contains("2·10⁹"), "no readable tick in the SVG");
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| t.split('>').nth(1))
        .map(|t| t.split('<').next().unwrap_or("").trim())
        .collect();
    assert_eq!(
        texts.iter().filter(|t| **t == "line").count(),
        1,
        "{texts:?}"
    );
}
