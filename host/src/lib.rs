//! # hisplat-host
//!
//! The std side of hisplat: built-in phantoms, PNG images, the error metric,
//! multi-threaded frame rendering over the core's tiles, and the `hisplat`
//! command line ([`cli`]).

#![warn(missing_docs)]

pub mod budget;
pub mod cli;
pub mod error;
pub mod files;
pub mod frame;
pub mod image;
pub mod metrics;
pub mod npy;
pub mod output;
pub mod phantom;
pub mod plot;
pub mod progress;
pub mod reorder;
pub mod scene;
pub mod slabs;
pub mod tradeoff;
pub mod transfer;
pub mod wavelets;

pub use error::{Error, Result};
pub use frame::{bands, render, render_as, Numeric, Rendered};
pub use image::Image;
pub use metrics::{compare, ImageError};
