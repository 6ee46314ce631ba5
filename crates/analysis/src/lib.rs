//! whitted-analysis: what users measure with whitted's images, built on the renderer
//! library. [`diff`] compares two EXR files in the metrics of OpenImageIO's idiff,
//! [`compare`] renders a scene at several bounce limits and shows what the mirror bounces
//! add, [`study`] sweeps settings for error against run time, [`analytic`] computes the
//! closed-form image of a lone sphere to measure against, and [`figure`] draws the plots
//! and contact sheets; [`farm`] merges and checks the parts of a render split over
//! a farm's jobs. Like the renderer, it prints nothing: progress goes to a
//! [`whitted::job::Observer`] and results come back as data.
//!
//! ```no_run
//! use std::path::Path;
//! let a = whitted_analysis::diff::read_exr(Path::new("a.exr")).unwrap();
//! let b = whitted_analysis::diff::read_exr(Path::new("b.exr")).unwrap();
//! let rows = whitted_analysis::diff::compare(&a, &b, "").unwrap();
//! print!("{}", whitted_analysis::diff::table(&rows));
//! ```

pub mod analytic;
pub mod bench;
pub mod compare;
pub mod diff;
mod error;
pub mod farm;
pub mod figure;
pub mod study;

pub use error::Error;
