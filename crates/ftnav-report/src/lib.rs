//! # ftnav-report
//!
//! Statistics, figures and the HTML report of ftnav experiments.
//!
//! | module | contents |
//! |---|---|
//! | [`stats`] | Wilson intervals, quantiles, histograms, bootstrap intervals, two-sample tests |
//! | [`results`] | the per-(policy, fault) summaries of `results.json` and `episodes.csv` |
//! | [`figures`] | histograms, box plots, coverage maps, trajectories, training curves, survival bars (SVG + PNG) |
//! | [`html`] | the self-contained HTML report |

pub mod figures;
pub mod html;
pub mod results;
pub mod stats;
