//! Placeholder until the feature extractors land (branch `features`); replaced by the merge.
#![allow(missing_docs, unused_variables)]
use crate::sim::{MatchState, SimConfig};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FeatureSet {
    #[default]
    Low,
    High,
}

pub fn feature_count(set: FeatureSet, teammates: usize, opponents: usize) -> usize {
    match set {
        FeatureSet::Low => 58 + 9 * teammates + 9 * opponents + 1,
        FeatureSet::High => 10 + 6 * teammates + 3 * opponents + 2,
    }
}

pub fn low_level(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    last_action_ok: bool,
    out: &mut Vec<f32>,
) {
    out.clear();
    out.resize(feature_count(FeatureSet::Low, 0, 0), 0.0);
}

pub fn high_level(
    state: &MatchState,
    cfg: &SimConfig,
    me: usize,
    last_action_ok: bool,
    out: &mut Vec<f32>,
) {
    out.clear();
    out.resize(feature_count(FeatureSet::High, 0, 0), 0.0);
}

pub fn step0_low_level(cfg: &SimConfig, teammates: usize, opponents: usize, out: &mut Vec<f32>) {
    out.clear();
    out.resize(feature_count(FeatureSet::Low, teammates, opponents), 0.0);
}

pub fn step0_high_level(cfg: &SimConfig, teammates: usize, opponents: usize, out: &mut Vec<f32>) {
    out.clear();
    out.resize(feature_count(FeatureSet::High, teammates, opponents), 0.0);
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureInfo {
    pub index: usize,
    pub name: String,
    pub min: f32,
    pub max: f32,
}

pub fn feature_names(set: FeatureSet, teammates: usize, opponents: usize) -> Vec<FeatureInfo> {
    (0..feature_count(set, teammates, opponents))
        .map(|i| FeatureInfo {
            index: i,
            name: format!("f{i}"),
            min: -1.0,
            max: 1.0,
        })
        .collect()
}
