//! Native side of the native/wasm agreement: the pretrained model's decisions on test states equal
//! the committed fixture (which `tests/node.rs` checks under wasm). `UPDATE_FIXTURES=1` rewrites
//! it (after retraining `www/models/triple-gail-web.bin`).
#![cfg(not(target_arch = "wasm32"))]

#[path = "agreement_rows.rs"]
mod rows;

#[test]
fn the_pretrained_models_decisions_match_the_fixture() {
    let (p, a) = rows::decisions();
    assert_eq!((p.len(), a.len()), (300, 200));
    if std::env::var("UPDATE_FIXTURES").is_ok() {
        let v = serde_json::json!({ "probabilities": p, "actions": a });
        std::fs::write(
            "tests/fixtures/pretrained-decisions.json",
            v.to_string() + "\n",
        )
        .unwrap();
        return;
    }
    let (fp, fa) = rows::fixture();
    let (dp, da) = (rows::max_diff(&p, &fp), rows::max_diff(&a, &fa));
    println!("native vs fixture: probabilities {dp:e}, actions {da:e}");
    assert!(dp <= rows::TOLERANCE && da <= rows::TOLERANCE, "{dp} {da}");
}
