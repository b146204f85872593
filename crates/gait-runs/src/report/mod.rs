//! Reporting, the top layer: the Markdown report from the typed summaries
//! ([`markdown`], re-exported here), its HTML pages ([`html`]), and `reproduce`, the
//! whole paper in one process ([`reproduce`]).

pub mod html;
pub mod markdown;
pub mod reproduce;

pub use markdown::*;
