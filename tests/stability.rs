//! The reduced stability sweep (`gemscope stability --quick`): every case where renderers
//! break must stay finite, conserve (or never create) energy and be continuous.

use gemscope::accuracy::stability::{CASES, Effort, run};

#[test]
fn every_stability_case_passes() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let cases = run(Effort::quick(), &pool);
    assert_eq!(cases.len(), CASES, "the progress bar's count of cases");
    let failed: Vec<String> = cases
        .iter()
        .filter(|c| !c.passed)
        .map(|c| format!("{}: {}", c.name, c.measured))
        .collect();
    assert!(failed.is_empty(), "{failed:#?}");
}
