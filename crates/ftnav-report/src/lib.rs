//! # ftnav-report
//!
//! Statistics, figures and the HTML report of ftnav experiments.
//!
//! | module | contents |
//! |---|---|
//! | [`stats`] | Wilson intervals, quantiles, histograms, bootstrap intervals, two-sample tests |
//! | [`results`] | the per-(policy, fault) summaries of `results.json` and `episodes.csv` |

pub mod results;
pub mod stats;
