//! View-dependent lighting: what a camera ray sees at a point beyond the view-independent
//! solution. The final gather (direct light from the emitters by shadow rays, indirect light
//! from the solution over the hemisphere), the contact lines where one surface stands on
//! another, and the contact field (a small linear system of its own) that corrects the
//! solution's light near them. It reads the solution through [`crate::shade::Shaded`]; the
//! pixel loop that calls it is [`crate::render`].

mod contact_field;
mod contact_lines;
pub mod gather;

pub use gather::{FinalGather, GatherScene};
