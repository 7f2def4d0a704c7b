//! `docs/features.md` is generated from `hfo::features::feature_names`; this test keeps it current.
//! Regenerate with `HALFFIELD_BLESS=1 cargo test --test docs_features` (never blessed silently).

use halffield::hfo::features::{FeatureSet, feature_names};

fn table() -> String {
    let mut s = String::from(
        "# HFO state features\n\nGenerated from `hfo::features::feature_names` (`halffield tasks --features TASK` prints the\n\
         same for any task). T = teammates, O = opponents in the vector. Encodings: `shared/spec/hfo.md` §3–4.\n",
    );
    for (set, t, o, title) in [
        (FeatureSet::Low, 0, 0, "Low level, 1v0 (59)"),
        (
            FeatureSet::Low,
            0,
            1,
            "Low level, 1v1 against the goalie (68)",
        ),
        (FeatureSet::High, 0, 0, "High level, 1v0 (12)"),
        (FeatureSet::High, 0, 1, "High level, 1v1 (15)"),
        (FeatureSet::High, 1, 2, "High level, 2v2 (21)"),
    ] {
        s.push_str(&format!(
            "\n## {title}\n\n| index | name | min | max |\n|---|---|---|---|\n"
        ));
        for f in feature_names(set, t, o) {
            s.push_str(&format!(
                "| {} | `{}` | {} | {} |\n",
                f.index, f.name, f.min, f.max
            ));
        }
    }
    s
}

#[test]
fn feature_docs_are_current() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/features.md");
    let want = table();
    if std::env::var_os("HALFFIELD_BLESS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "docs/features.md is stale: regenerate with HALFFIELD_BLESS=1 cargo test --test docs_features"
    );
}
