//! The study's setups against the files they come from: the reproduction setup is the one the
//! committed calibration chose, and each setup's world is what its name says.

use ntnsim_reproduce::figures::{CALIBRATED_SCENARIO, SETUPS, Setup, figures};

fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
}

#[test]
fn the_reproduction_setup_is_the_committed_calibrations_choice() {
    let chosen = std::fs::read_to_string(repo("docs/calibration/setup.ron")).expect("setup.ron");
    assert_eq!(
        chosen, CALIBRATED_SCENARIO,
        "scenarios/paper_calibrated.ron is not what docs/calibration chose: copy docs/calibration/setup.ron"
    );
    let scores = std::fs::read_to_string(repo("docs/calibration/scores.csv")).expect("scores.csv");
    // `…,"EXTRA",CHOSEN,…`: the chosen column follows the quoted extra setting.
    let chosen_rows: Vec<&str> = scores.lines().filter(|l| l.contains("\",true,")).collect();
    assert!(!chosen_rows.is_empty(), "no chosen candidate in scores.csv");
    let world = Setup::Calibrated
        .scenario()
        .expect("the calibrated setup")
        .world;
    let area_km = world.area.width_m / 1000.0;
    assert!(
        chosen_rows
            .iter()
            .all(|l| l.contains(&format!(",{area_km},"))),
        "scores.csv chose another area than {area_km} km"
    );
}

#[test]
fn each_setup_has_its_area_and_the_hap_above_its_centre() {
    for (setup, side_m) in [(Setup::Model, 2000.0), (Setup::Literal, 200_000.0)] {
        let w = setup.scenario().expect("a setup").world;
        assert_eq!(
            (w.area.width_m, w.area.height_m),
            (side_m, side_m),
            "{}",
            setup.name()
        );
        assert_eq!(
            w.hap.position_m,
            [side_m / 2.0, side_m / 2.0, 20000.0],
            "{}",
            setup.name()
        );
    }
    let w = Setup::Calibrated.scenario().expect("a setup").world;
    let side = w.area.width_m;
    assert_eq!(w.hap.position_m, [side / 2.0, side / 2.0, 20000.0]);
}

#[test]
fn every_figure_builds_in_every_setup_and_names_the_ranges_the_paper_does_not_state() {
    for figure in figures() {
        for setup in SETUPS {
            figure.base(setup).expect("a figure's world");
        }
        assert!(!figure.caption().starts_with("Fig."), "{}", figure.paper);
    }
    let noted: Vec<&str> = figures()
        .iter()
        .filter(|f| f.range_note.is_some())
        .map(|f| f.id)
        .collect();
    assert_eq!(noted, ["uav_power", "subchannels"]);
}
