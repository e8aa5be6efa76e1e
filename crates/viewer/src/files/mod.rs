//! Files the program reads and writes: images (PNG with text chunks, EXR, animated PNG previews), screenshot recipes, contact
//! sheets, and the comparison of two images.

pub mod animation;
pub mod compare;
pub mod output;
pub mod recent;
pub mod recipe;
pub mod scratch;
pub mod sheet;
pub mod shipped;
