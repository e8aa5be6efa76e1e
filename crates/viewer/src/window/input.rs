//! The window's input, one frame at a time. egui reads the pointer where it is at the end of a frame's
//! events, and a widget whose drag ends in that frame takes that position as the release's: on a slow
//! frame, a slider released and the pointer moved on (to the 3-D view, left of the panel) before the
//! frame began went to the end of its rail nearest the pointer, its minimum. So a frame's events stop at
//! the first pointer move after a button's release; the rest wait for the next frame, which comes at once.

use egui::Event;

/// The events of `events` after the first release of a pointer button that are from the first pointer
/// move away from the release on: taken out of `events` (which keeps the release, and a press or
/// release that follows it at the same place, so a double click stays in one frame) and returned.
pub fn split_after_release(events: &mut Vec<Event>) -> Vec<Event> {
    let mut released_at = None;
    for (i, event) in events.iter().enumerate() {
        match (event, released_at) {
            (Event::PointerButton { pressed: false, pos, .. }, None) => released_at = Some(*pos),
            (Event::PointerMoved(pos), Some(at)) if *pos != at => return events.split_off(i),
            (Event::PointerGone, Some(_)) => return events.split_off(i),
            _ => {}
        }
    }
    Vec::new()
}

/// Events held back from one frame for the next (`split_after_release`).
#[derive(Default)]
pub struct HeldEvents(Vec<Event>);

impl HeldEvents {
    /// `input` with the events held from the frame before in front of its own, cut after its first
    /// release; what is cut is held for the next frame.
    pub fn frame(&mut self, mut input: egui::RawInput) -> egui::RawInput {
        let mut events = std::mem::take(&mut self.0);
        events.append(&mut input.events);
        self.0 = split_after_release(&mut events);
        input.events = events;
        input
    }

    /// Whether events wait for the next frame (which must then be drawn without waiting for more input).
    pub fn waiting(&self) -> bool {
        !self.0.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{pos2, Modifiers, PointerButton, Pos2};

    fn button(pos: Pos2, pressed: bool) -> Event {
        Event::PointerButton { pos, button: PointerButton::Primary, pressed, modifiers: Modifiers::NONE }
    }

    #[test]
    fn a_move_after_a_release_waits_for_the_next_frame() {
        let mut events =
            vec![Event::PointerMoved(pos2(10.0, 5.0)), button(pos2(10.0, 5.0), false), Event::PointerMoved(pos2(-300.0, 5.0)), Event::Text("a".into())];
        let held = split_after_release(&mut events);
        assert_eq!(events, vec![Event::PointerMoved(pos2(10.0, 5.0)), button(pos2(10.0, 5.0), false)]);
        assert_eq!(held, vec![Event::PointerMoved(pos2(-300.0, 5.0)), Event::Text("a".into())]);
    }

    #[test]
    fn a_double_click_stays_in_one_frame_and_a_drag_is_not_cut() {
        let at = pos2(3.0, 4.0);
        let mut click = vec![button(at, true), button(at, false), Event::PointerMoved(at), button(at, true), button(at, false)];
        assert!(split_after_release(&mut click).is_empty());
        assert_eq!(click.len(), 5);
        let mut drag = vec![button(at, true), Event::PointerMoved(pos2(8.0, 4.0)), Event::PointerMoved(pos2(16.0, 4.0))];
        assert!(split_after_release(&mut drag).is_empty());
    }

    #[test]
    fn held_events_come_first_in_the_next_frame_and_are_cut_again() {
        let mut held = HeldEvents::default();
        let raw = |events| egui::RawInput { events, ..Default::default() };
        let first = held.frame(raw(vec![
            button(pos2(1.0, 1.0), false),
            Event::PointerMoved(pos2(2.0, 1.0)),
            button(pos2(2.0, 1.0), true),
            button(pos2(2.0, 1.0), false),
            Event::PointerMoved(pos2(9.0, 9.0)),
        ]));
        assert_eq!(first.events.len(), 1);
        assert!(held.waiting());
        let second = held.frame(raw(vec![Event::Text("b".into())]));
        assert_eq!(second.events, vec![Event::PointerMoved(pos2(2.0, 1.0)), button(pos2(2.0, 1.0), true), button(pos2(2.0, 1.0), false)]);
        let third = held.frame(raw(Vec::new()));
        assert_eq!(third.events, vec![Event::PointerMoved(pos2(9.0, 9.0)), Event::Text("b".into())]);
        assert!(!held.waiting());
    }
}
