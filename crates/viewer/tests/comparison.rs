//! The comparison methods' known behaviour, measured on the scenes `compare-methods` generates: GTAO (the
//! analytic cosine-weighted integral over the depth buffer) comes closer to classic AO than Alchemy does;
//! the view dependence at a crease, which the talk shows for HBAO, measured for both (Alchemy's is far
//! larger); and the contact case
//! ranks what a screen-space method cannot see.

// Helpers outside #[test] functions unwrap too: a panic is the report.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ao_core::gpu::GpuContext;
use ao_core::Method;
use ao_viewer::gpu::render::Renderer;
use ao_viewer::measure::methods::{self, CaseSettings};
use ao_viewer::model::builtin;

fn renderer() -> Option<Renderer> {
    GpuContext::for_tests().map(|ctx| Renderer::new(ctx).unwrap())
}

#[test]
fn gtao_comes_closer_to_classic_ao_than_alchemy_on_the_corner_scene() {
    let Some(mut renderer) = renderer() else { return };
    let settings = CaseSettings { size: (320, 180), spp: 256, radius: 0.5 };
    let camera = methods::angle_camera(methods::VIEW_ELEVATION);
    let (rmse, noise) = methods::view_rmse(&mut renderer, &builtin::angle_scene(), &camera, settings, &[Method::Alchemy, Method::Gtao]).unwrap();
    let (alchemy, gtao) = (rmse[0].1, rmse[1].1);
    eprintln!("RMSE against classic AO: Alchemy {alchemy:.4}, GTAO {gtao:.4} (reference noise {noise:.4})");
    // Both include the reference's own noise in quadrature; the gap must exceed it.
    assert!(gtao + noise < alchemy, "GTAO {gtao:.4} is not closer to classic AO than Alchemy {alchemy:.4} by more than the noise {noise:.4}");
}

/// The talk's "Viewing Angle" slide sets HBAO beside Alchemy, and lists view dependence among Alchemy's own
/// limitations. Measured at the crease point from 10 to 89 degrees: both change with the view by more than
/// the reference at the pixels does (their footprints), and here Alchemy changes more than HBAO, whose
/// horizon angles are taken in the plane its samples lie in (docs/comparison.md).
#[test]
fn alchemy_depends_on_the_view_at_a_crease_far_more_than_hbao() {
    let Some(mut renderer) = renderer() else { return };
    let settings = CaseSettings { size: (480, 270), spp: 64, radius: 0.5 };
    let case = methods::angle_case(&mut renderer, settings, &[Method::Alchemy, Method::Hbao], &methods::ELEVATIONS, false).unwrap();
    let crease = case.points.iter().position(|(name, _)| *name == "crease").unwrap();
    let alchemy = case.stats(Method::Alchemy, crease).unwrap();
    let hbao = case.stats(Method::Hbao, crease).unwrap();
    let footprint = case.reference_spread(crease);
    eprintln!(
        "crease spread: Alchemy {:.3}, HBAO {:.3}, reference at the pixels {footprint:.3}; poses {}/{}",
        alchemy.spread,
        hbao.spread,
        alchemy.poses,
        case.elevations.len()
    );
    assert!(alchemy.poses >= 6 && hbao.poses >= 6, "the crease point was resolved in too few poses");
    // Alchemy's spread is view dependence: far beyond what the pixels' footprints explain. HBAO's, with
    // its elevations taken from the view vector and a converged march, stays near the footprints' own.
    assert!(alchemy.spread > 2.0 * footprint, "Alchemy's spread {:.3} is within what the footprints explain ({footprint:.3})", alchemy.spread);
    assert!(alchemy.spread > hbao.spread + 0.05, "Alchemy {:.3} vs HBAO {:.3}: the measured order changed", alchemy.spread, hbao.spread);
}

/// Contact shadows: under a resting sphere's overhang the floor is visible only through a sliver, so every
/// method misses most of the occlusion there; VO, which takes everything behind the depth buffer as solid,
/// misses least. At a box's foot, where the occluder is in view, the converged methods all stay within 0.1.
#[test]
fn the_contact_case_separates_what_each_method_can_see() {
    let Some(mut renderer) = renderer() else { return };
    let settings = CaseSettings { size: (320, 180), spp: 64, radius: 0.5 };
    let case = methods::contact_case(&mut renderer, settings, &Method::ALL, false).unwrap();
    let object = |name: &str| case.objects.iter().position(|o| o.name == name).unwrap();
    let rmse = |run: &methods::MethodRun, k: usize| methods::rmse_over(&run.converged, &case.references[1], case.contact_region(k));
    let (sphere, slab) = (object("sphere resting"), object("slab resting"));
    let vo = case.runs.iter().find(|r| r.method == Method::Vo).unwrap();
    for run in &case.runs {
        let (at_sphere, at_slab) = (rmse(run, sphere), rmse(run, slab));
        eprintln!("{}: sphere {at_sphere:.3}, slab {at_slab:.3}", run.method);
        assert!(at_slab < 0.12, "{}: {at_slab:.3} at the resting slab", run.method);
        assert!(at_sphere > at_slab, "{}: the sphere's hidden underside should cost more than the slab", run.method);
        if run.method != Method::Vo {
            assert!(rmse(vo, sphere) < at_sphere, "VO should miss least under the sphere");
        }
    }
}
