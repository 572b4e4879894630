//! The study's figures against the scenario files they take their regimes from.

use ntnsim_experiment::scenario::Scenario;
use ntnsim_reproduce::figures::figures;

#[test]
fn each_regime_plays_its_figure_file_values() {
    for figure in figures() {
        let Some(regime) = &figure.ours else { continue };
        let file = Scenario::parse(regime.text, regime.path).expect("a shipped scenario");
        let axis = &file.sweep.as_ref().expect("a sweep").axes[0];
        assert_eq!(axis.path, figure.axis, "{}", regime.path);
        let values: Vec<f64> = axis.values.iter().filter_map(|v| v.as_f64()).collect();
        assert_eq!(values, regime.values, "{}", regime.path);
    }
}
