//! The controls of the AO parameters, built from their declarations (`ao_core::params`): each field's
//! section, label, hint, kind and range come from there, so a new field gets its control without an edit
//! here. A field the live method does not read is greyed out, and so is a field that matters only while
//! another has some value (the LOD bands while `lod` is on). The radius keeps a control of its own ("σ
//! follows r").

use ao_core::params::{decimal, Kind, Section, Value};
use ao_core::{AoParams, Field};
use egui::Color32;

use crate::model::scene::significant;

/// The slider's own range for `field` holding `value`: its whole valid range, except that a logarithmic
/// range wider than three decades is narrowed to 1.5 decades either side of `around` (the scene's default),
/// so a drag moves the value by steps an artist can control. A value outside that (typed, or left behind
/// when the radius moved `around`) gets the same span around itself instead, so the handle always shows
/// the value and grabbing it does not make it jump; a drag cannot leave the rail, so the range then stays
/// put while it lasts. Typed values may still take the whole valid range.
pub fn slider_range(field: Field, around: f32, value: f32) -> (f32, f32) {
    let Some(range) = field.range() else { return (0.0, 1.0) };
    let (min, max) = (range.min as f32, range.max as f32);
    let decades = if min > 0.0 { (max / min).log10() } else { f32::INFINITY };
    if !range.logarithmic || decades <= 3.0 || !(around.is_finite() && around > 0.0) {
        return (min, max);
    }
    let spread = 10f32.powf(1.5);
    let span = |c: f32| ((c / spread).max(min), (c * spread).min(max));
    let around_span = span(around);
    if holds(around_span, value) || !(value.is_finite() && value > 0.0) {
        around_span
    } else {
        span(value)
    }
}

/// Whether the rail `lo..=hi` holds `value`: a value at an end, as f32 rounding leaves it, is inside.
fn holds((lo, hi): (f32, f32), value: f32) -> bool {
    value >= lo * (1.0 - 1e-4) && value <= hi * (1.0 + 1e-4)
}

/// Where a fine drag (shift held) of `dx` points on a slider `width` points wide over `lo..=hi` takes
/// `value`: a tenth of what the same drag does without shift.
pub fn fine_drag(value: f32, dx: f32, width: f32, (lo, hi): (f32, f32), logarithmic: bool) -> f32 {
    let t = 0.1 * dx / width.max(1.0);
    if logarithmic && lo > 0.0 && value > 0.0 {
        value * (hi / lo).powf(t)
    } else {
        value + (hi - lo) * t
    }
}

/// `v` as the panel shows numbers: six significant digits without trailing zeros, in scientific notation
/// below 0.001 and from 100000 up, so no value that is not 0 reads as 0 (ε at 1e-12 showed "0"), a value
/// typed with up to six digits reads back exactly when its field is edited again, and f32 noise
/// (0.42000002) does not show.
pub fn number_text(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let trim = |s: String| if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let s = format!("{v:.5e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{exponent}", trim(mantissa.to_string()))
    }
}

/// A slider for the float `field` over `slider_range(field, around, value)`, with typed entry over the whole
/// valid range and a fine drag with shift; its label and hint are the field's.
fn slider_f32(ui: &mut egui::Ui, value: &mut f32, field: Field, around: f32) -> bool {
    let Some(range) = field.range() else { return false };
    // The rail's range stays while the slider is held (one around a value outside the default's range
    // would otherwise follow the value the press set, frame after frame) and afterwards as long as the
    // value is inside it, so a handle stays where it was let go; it is found again (`slider_range`) only
    // for a value outside it (typed, a new scene). Stored with whether the slider was held last frame.
    let key = egui::Id::unique(("slider range", field.name()));
    let stored = ui.data(|d| d.get_temp::<((f32, f32), bool)>(key));
    let was_held = stored.is_some_and(|(_, held)| held);
    let (lo, hi) = match stored {
        Some((range, held)) if held || holds(range, *value) => range,
        _ => slider_range(field, around, *value),
    };
    let before = *value;
    // A fine drag (shift held on a slider already held): the value moves by a tenth of the pointer's move
    // this frame, before the slider is drawn, and the slider's own move to the pointer is not taken, so
    // the handle drawn is the value kept (it used to be drawn under the pointer and the fine value taken
    // behind it). The release frame is still one of the drag's: its moves count and the release sets nothing.
    let shift = ui.input(|i| i.modifiers.shift);
    let fine = was_held && shift;
    if fine {
        let dx = ui.input(|i| i.pointer.delta().x);
        *value = fine_drag(before, dx, ui.spacing().slider_width, (lo, hi), range.logarithmic).clamp(lo.min(before), hi.max(before));
    }
    let shown = std::cell::Cell::new(*value);
    let hint = format!("{}\nShift+drag: fine. Double-click the number to type one, {} to {}.", field.hint(), number_text(range.min), number_text(range.max));
    let r = labelled(
        ui,
        // A typed number is taken when the edit ends (Enter or focus lost), so its keystrokes are not each
        // clamped into range and written back while it is typed.
        egui::Slider::from_get_set(f64::from(lo)..=f64::from(hi), |set: Option<f64>| {
            if let Some(v) = set.filter(|_| !fine) {
                shown.set(v as f32);
            }
            f64::from(shown.get())
        })
        .logarithmic(range.logarithmic)
        .clamping(egui::SliderClamping::Never)
        .custom_formatter(|v, _| number_text(v))
        .custom_parser(|s| s.trim().parse::<f64>().ok())
        .update_while_editing(false),
        field.label(),
        &hint,
    );
    *value = shown.get();
    ui.data_mut(|d| d.insert_temp(key, ((lo, hi), r.is_pointer_button_down_on())));
    // A press with shift held moves nothing: the slider would put the value where the pointer pressed.
    if !was_held && shift && r.is_pointer_button_down_on() {
        *value = before;
    }
    *value = range.clamp_f32(*value);
    *value != before
}

/// `slider` with `label` after it, the hint shown over either (over a slider's own label egui shows none).
fn labelled(ui: &mut egui::Ui, slider: egui::Slider, label: &str, hint: &str) -> egui::Response {
    ui.horizontal(|ui| {
        let r = ui.add(slider).on_hover_text(hint);
        ui.add(egui::Label::new(label).wrap_mode(egui::TextWrapMode::Extend).sense(egui::Sense::hover())).on_hover_text(hint);
        r
    })
    .inner
}

/// A slider for the whole-number `field` over its valid range (odd numbers only where only they are valid).
fn slider_u32(ui: &mut egui::Ui, value: &mut u32, field: Field) -> bool {
    let Some(range) = field.range() else { return false };
    let before = *value;
    // A logarithmic range from 0 gives 0 the slider's left end and 1 the next step.
    let mut slider = egui::Slider::new(value, range.u32())
        .logarithmic(range.logarithmic)
        .smallest_positive(1.0)
        .clamping(egui::SliderClamping::Always)
        .update_while_editing(false);
    if range.odd {
        slider = slider.step_by(2.0);
    }
    let hint = if field.hint().is_empty() { field.label() } else { field.hint() };
    labelled(ui, slider, field.label(), hint);
    *value = range.clamp_u32(*value);
    *value != before
}

/// The control of one field of `p`, over `around` for a float's slider; true when it changed the value.
pub fn field_control(ui: &mut egui::Ui, p: &mut AoParams, field: Field, around: f32) -> bool {
    let value = match (field.spec().kind, p.get(field)) {
        (Kind::Float(_), Value::Float(mut v)) => slider_f32(ui, &mut v, field, around).then_some(Value::Float(v)),
        (Kind::Int(_), Value::Int(mut v)) => slider_u32(ui, &mut v, field).then_some(Value::Int(v)),
        (Kind::Bool, Value::Bool(mut v)) => ui.checkbox(&mut v, field.label()).on_hover_text(field.hint()).changed().then_some(Value::Bool(v)),
        (Kind::Choice(choices), Value::Choice(mut current)) => {
            let mut changed = false;
            ui.horizontal(|ui| {
                ui.label(field.label()).on_hover_text(field.hint());
                for c in choices {
                    changed |= ui.selectable_value(&mut current, c.name, c.label).on_hover_text(c.hint).changed();
                }
            });
            changed.then_some(Value::Choice(current))
        }
        _ => None,
    };
    // The control only offers values of the field's own kind and range, so `put` cannot fail.
    value.is_some_and(|v| p.put(field, v).is_ok())
}

/// Sets the radius to `radius`, and σ with it when `sigma_follows` (keeping σ/r: the estimate's sum falls
/// as 1/r for the same geometry, so with σ fixed a larger r comes out lighter, against what an artist
/// raising the radius expects).
pub fn set_radius(p: &mut AoParams, radius: f32, sigma_follows: bool) {
    if sigma_follows && p.radius > 0.0 {
        if let Some(range) = Field::sigma.range() {
            let (sigma, from, to) = (decimal(p.sigma), decimal(p.radius), decimal(radius));
            // The shortest decimal within a millionth: a drag scales σ once a frame, and the products'
            // rounding would otherwise pile up into digits nobody set (3.6000001 at r = 6); snapped so,
            // σ comes back to 0.6 r exactly whenever that is short.
            p.sigma = range.clamp_f32(shortest_near(sigma * to / from, 1e-6) as f32);
        }
    }
    p.radius = radius;
}

/// The decimal with the fewest significant digits within `tolerance` (relative) of `x`.
fn shortest_near(x: f64, tolerance: f64) -> f64 {
    (1..=17).map(|digits| significant(x, digits)).find(|y| (y - x).abs() <= tolerance * x.abs()).unwrap_or(x)
}

/// Whether the control of `field` is live for the parameters `p`: the live method reads it, and the field
/// it waits on (if any) has the value it waits for. Otherwise it is greyed out.
pub fn active(field: Field, p: &AoParams) -> bool {
    p.method.reads(field) && field.spec().when.is_none_or(|(other, value)| p.get(other) == value)
}

/// The value a float slider centres on: the scene's default, with σ and ε scaled as the radius has been
/// from it (σ is a length, ε an area).
fn around(field: Field, p: &AoParams, defaults: &AoParams) -> f32 {
    let scale = p.radius / defaults.radius;
    match (field, defaults.get(field)) {
        (Field::sigma, Value::Float(v)) => v * scale,
        (Field::epsilon, Value::Float(v)) => v * scale * scale,
        (_, Value::Float(v)) => v,
        _ => 0.0,
    }
}

/// The controls of one section's fields, in declaration order; true when one changed.
pub fn section_controls(ui: &mut egui::Ui, section: Section, p: &mut AoParams, defaults: &AoParams, sigma_follows: &mut bool) -> bool {
    let mut changed = false;
    ui.heading(section.title());
    for &field in Field::ALL.iter().filter(|f| f.spec().section == section) {
        ui.add_enabled_ui(active(field, p), |ui| {
            if field == Field::radius {
                changed |= radius_control(ui, p, defaults, sigma_follows);
            } else {
                changed |= field_control(ui, p, field, around(field, p, defaults));
            }
        });
        if let ao_core::method::Reads::Marches { field: split, .. } = p.method.spec().reads {
            if split == field {
                let (d, s) = p.directions_and_steps();
                ui.label(format!("{d} directions × {s} steps = {} depth reads", p.reads_per_pixel()));
            }
        }
    }
    changed
}

/// The radius, with the "σ follows r" switch.
fn radius_control(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams, sigma_follows: &mut bool) -> bool {
    let mut radius = p.radius;
    let changed = slider_f32(ui, &mut radius, Field::radius, defaults.radius);
    if changed {
        set_radius(p, radius, *sigma_follows);
    }
    // The warnings sit on the switch's own row, so one appearing never moves the controls below it under
    // the pointer (a line of its own pushed them down 45 points).
    ui.horizontal(|ui| {
        ui.checkbox(sigma_follows, "σ follows r")
            .on_hover_text("Moving r scales σ with it (σ/r stays, as in the scene's default σ = 0.6 r); off, a larger r with the same σ comes out lighter");
        let warning = Color32::from_rgb(230, 160, 60);
        if p.radius > 100.0 * defaults.radius {
            ui.colored_label(warning, "⚠ r > 100× default").on_hover_text(format!(
                "r is over 100 times this scene's default ({}): every surface then samples most of the scene, the sum grows with σ over the distances, and the AO goes towards black",
                number_text(f64::from(defaults.radius))
            ));
        }
        let (ratio, default_ratio) = (p.sigma / p.radius, defaults.sigma / defaults.radius);
        if !*sigma_follows && (ratio - default_ratio).abs() > 1e-3 * default_ratio {
            ui.colored_label(warning, format!("σ/r {ratio:.3}, default {default_ratio:.3}"))
                .on_hover_text("σ over r differs from the scene's default: a larger r with the same σ is lighter");
        }
    });
    changed
}

/// Controls for every `AoParams` field, section by section, and Reset; true when one changed. Ranges are
/// the validated ones, so the controls cannot produce an invalid value. `sigma_follows` is the "σ follows
/// r" switch.
pub fn params_controls(ui: &mut egui::Ui, p: &mut AoParams, defaults: &AoParams, sigma_follows: &mut bool) -> bool {
    let mut changed = false;
    // The rails narrow with a narrow panel, so the numbers and labels stay in view.
    ui.spacing_mut().slider_width = (ui.available_width() - 220.0).clamp(80.0, 170.0);
    for section in Section::ALL {
        changed |= section_controls(ui, section, p, defaults, sigma_follows);
    }
    if ui.button("Reset to defaults").clicked() {
        *p = *defaults;
        // The defaults' σ is the radius's, so the switch that keeps it so is on again too.
        *sigma_follows = true;
        changed = true;
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use ao_core::Method;

    #[test]
    fn wide_logarithmic_ranges_are_narrowed_around_the_default_and_shift_drags_finely() {
        // The radius's valid range spans ten decades; the slider spans three around the scene's value.
        let (lo, hi) = slider_range(Field::radius, 0.5, 0.5);
        assert!((hi / lo - 1000.0).abs() < 1.0 && lo < 0.5 && hi > 0.5, "{lo}..{hi}");
        // Narrow or linear ranges stay whole.
        assert_eq!(slider_range(Field::contrast, 1.0, 1.0), (0.05, 20.0));
        assert_eq!(slider_range(Field::guard_band_px, 16.0, 16.0), (0.0, 512.0));
        // A fine drag across the whole slider moves the value a tenth of the way (in the slider's own scale).
        let fine = fine_drag(lo, 200.0, 200.0, (lo, hi), true);
        assert!((fine / lo - 1000f32.powf(0.1)).abs() < 1e-3, "{fine}");
        assert!((fine_drag(1.0, 50.0, 100.0, (0.0, 20.0), false) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn a_value_outside_the_narrowed_range_gets_a_range_around_itself_and_one_at_an_end_keeps_it() {
        // ε's range follows r² (r 0.7 -> 4: 1.96e-5 -> 6.4e-4), the value stays where it was typed.
        let around = 1.96e-5 * (4.0f32 / 0.7).powi(2);
        let (lo, hi) = slider_range(Field::epsilon, around, 1.96e-5);
        assert!(lo < 1.96e-5 && hi > 1.96e-5 && (hi / lo - 1000.0).abs() < 1.0, "{lo}..{hi}");
        // Inside, and at either end (where a drag can take it), the range stays the one around `around`.
        let (a, b) = slider_range(Field::epsilon, around, around);
        assert!(a < around && b > around);
        assert_eq!(slider_range(Field::epsilon, around, a), (a, b));
        assert_eq!(slider_range(Field::epsilon, around, b), (a, b));
    }

    #[test]
    fn sigma_following_the_radius_reads_as_typed() {
        let mut p = AoParams::scaled_to(0.7);
        set_radius(&mut p, 1.5, true);
        assert_eq!((p.radius.to_string(), p.sigma.to_string()), ("1.5".to_string(), "0.9".to_string()));
        set_radius(&mut p, 0.7, true);
        assert_eq!(p.sigma.to_string(), "0.42");
        // A drag: many small steps, each scaling σ, end on a σ as short as the radius's.
        for step in 1..=200 {
            set_radius(&mut p, 0.7 + 5.3 * step as f32 / 200.0, true);
        }
        assert_eq!((p.radius.to_string(), p.sigma.to_string()), ("6".to_string(), "3.6".to_string()));
        set_radius(&mut p, 4.0, false);
        assert_eq!(p.sigma.to_string(), "3.6", "σ stays when it does not follow");
    }

    #[test]
    fn fields_are_live_for_the_methods_that_read_them_and_while_the_fields_they_wait_on_allow() {
        let alchemy = AoParams::default();
        assert!(active(Field::sigma, &alchemy) && active(Field::radius, &alchemy));
        assert!(!active(Field::hbao_directions, &alchemy));
        assert!(!active(Field::lod_max_bands, &alchemy), "the bands wait on lod");
        assert!(active(Field::lod_max_bands, &AoParams { lod: true, ..alchemy }));
        let vo = AoParams { method: Method::Vo, ..alchemy };
        assert!(active(Field::bias, &vo) && !active(Field::epsilon, &vo) && !active(Field::lod, &vo));
        assert!(!active(Field::filter_depth_sharpness, &vo), "waits on depth edges");
        assert!(active(Field::filter_depth_sharpness, &AoParams { filter_edges: ao_core::FilterEdges::Depth, ..vo }));
        assert!(!active(Field::temporal_frames, &vo), "waits on accumulation");
        let hbao = AoParams { method: Method::Hbao, ..alchemy };
        assert!(active(Field::hbao_angle_bias, &hbao) && !active(Field::gtao_slices, &hbao));
        // Every field has a label, and is in a section the panel shows.
        for f in Field::ALL {
            assert!(!f.label().is_empty(), "{f} has no label");
            assert!(Section::ALL.contains(&f.spec().section));
        }
    }

    #[test]
    fn numbers_read_as_what_they_are_and_never_as_zero() {
        for (v, text) in [
            (0.7, "0.7"),
            (0.42, "0.42"),
            (8.7412815, "8.74128"),
            (256.0, "256"),
            (1e-4, "1e-4"),
            (1.96e-5, "1.96e-5"),
            (1e-12, "1e-12"),
            (1e5, "1e5"),
            (0.0, "0"),
        ] {
            assert_eq!(number_text(v), text);
        }
        // f32 noise does not show, and a value typed with six digits is shown (and edited again) as typed.
        assert_eq!(number_text(f64::from(0.6f32 * 0.7f32)), "0.42");
        for typed in ["0.00012345", "123.456", "0.1", "2.5", "9.87654e-7"] {
            let stored = f64::from(typed.parse::<f32>().unwrap());
            let shown = number_text(stored);
            assert_eq!(shown.parse::<f32>().unwrap(), typed.parse::<f32>().unwrap(), "{typed} shows as {shown}");
        }
        for v in [1e-12, 3.3e-7, 0.00123, 12345.6, 9.99e7] {
            let back: f64 = number_text(v).parse().unwrap();
            assert!(back != 0.0 && (back - v).abs() <= 1e-3 * v, "{v} reads as {}", number_text(v));
        }
    }
}
