//! The `own_depth` example runs (on lavapipe in CI) and its AO is what the scene it draws must give:
//! darker in the creases where its boxes meet the floor than on the open floor in front of them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../examples/own_depth.rs"]
mod own_depth;

mod support;

use glam::Vec3;

#[test]
fn the_example_darkens_its_creases_and_leaves_the_open_floor() {
    let Some(ctx) = support::gpu() else { return };
    let ao = own_depth::render(&ctx.device, &ctx.queue).unwrap();
    let (w, h) = own_depth::SIZE;
    assert_eq!(ao.len(), (w * h) as usize);
    let around = |p: Vec3| {
        let (x, y) = own_depth::pixel_of(p);
        let mut sum = 0.0;
        for dy in -2i32..=2 {
            for dx in -2i32..=2 {
                sum += f64::from(ao[((y as i32 + dy) as u32 * w + (x as i32 + dx) as u32) as usize]) / 255.0;
            }
        }
        sum / 25.0
    };
    let open = around(Vec3::new(0.0, 0.0, 3.0));
    assert!(open > 0.97, "the open floor reads {open}");
    for (centre, half) in own_depth::BOXES {
        // The floor just in front of each box's front face.
        let crease = around(Vec3::new(centre[0], 0.0, centre[2] + half[2] + 0.05));
        assert!(crease < open - 0.25, "the crease in front of the box at {centre:?} reads {crease}, the open floor {open}");
    }
}
