//! # bugnav-report: the statistics of a sweep, and the page that shows them
//!
//! - [`stats`]: Wilson intervals, box plots with the authors' Tukey hinges, OLS,
//!   logistic regression by maximum likelihood with McFadden's pseudo-R^2, and the
//!   two-sample bootstrap test; each checked against numpy/scipy/statsmodels values;
//! - [`charts`]: grouped bar charts and box plots as SVG;
//! - [`conclusions`]: the paper's conclusions, each tested on the run's data;
//! - [`survey`]: the survey's pages (a study with a `[report] baseline`): rankings per
//!   condition with McNemar/Holm significance groups, robustness profiles, success
//!   against memory and sensor, the family table, the findings in words;
//! - [`report`]: `DIR/report/index.html` from a results folder, with the figures as SVG
//!   files, the tables as CSV and Markdown, and the paper's published numbers beside
//!   this run's; trajectory figures as small multiples (`trajectories`), every figure
//!   also as PDF on request, a table of contents at the top (`toc`).
//!
//! It reads results folders; it never changes them.
#![deny(missing_docs)]

pub mod charts;
pub mod conclusions;
mod paper;
pub mod report;
pub mod stats;
pub mod survey;
mod toc;
mod trajectories;
