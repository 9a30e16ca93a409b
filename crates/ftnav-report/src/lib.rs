//! # ftnav-report
//!
//! Statistics, figures and the HTML report of ftnav experiments.
//!
//! | module | contents |
//! |---|---|
//! | [`stats`] | Wilson intervals, quantiles, histograms, bootstrap intervals, two-sample tests |
//! | [`claims`] | the paper's claims checked against our figures; comparisons with tests and effect sizes |
//! | [`experiment`] | the study of `ftnav reproduce` as data (policies, presets, scenarios, sizes, comparisons) and its run |
//! | [`key`] | [`key::PolicyKey`]: a policy of the study by what it is |
//! | [`reproduction`] | the data model of a reproduction: `results.json` and the raw results the figures are drawn from |
//! | [`report`] | the data, figures and HTML page of `ftnav reproduce`, and its findings in words ([`report::summary`]) |
//! | [`results`] | the per-(policy, fault) summaries of `results.json` and `episodes.csv` |
//! | [`figures`] | histograms, box plots, coverage maps, trajectories, training curves, survival beside coverage, survival against coverage, the policies × faults grid (SVG + PNG) |
//! | [`samples`] | sample inputs of the figures (a small world, made-up entries), shared by the figure tests and the gallery example |
//! | [`html`] | the self-contained HTML report (first screen, folded blocks, sortable and filterable tables) |
//! | [`replay`] | recorded episodes (`replay.json`) and the interactive replay viewer |

pub mod claims;
pub mod experiment;
pub mod figures;
pub mod html;
pub mod key;
pub mod replay;
pub mod report;
pub mod reproduction;
pub mod results;
pub mod samples;
pub mod stats;
