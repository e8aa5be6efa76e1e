//! The timeline behind the Animation section (`window::ui`): which of the scene's glTF animations is
//! shown, at what time, and whether it plays (at a speed, looping or stopping at its end). Separate from
//! the camera path player, and able to run beside it. Each new time poses the scene (`Viewer::pose`).

use crate::model::scene::AnimationInfo;

/// The timeline's state.
pub struct Timeline {
    /// The animation shown, by index.
    pub animation: usize,
    /// Its time shown, seconds.
    pub t: f64,
    /// Seconds of animation per second of wall clock while playing.
    pub speed: f64,
    /// Playing past the end starts again at the beginning; otherwise it stops there.
    pub looping: bool,
    /// When playing: the wall-clock instant time `t` was shown at.
    playing_since: Option<(std::time::Instant, f64)>,
}

impl Default for Timeline {
    fn default() -> Self {
        Self { animation: 0, t: 0.0, speed: 1.0, looping: true, playing_since: None }
    }
}

impl Timeline {
    /// Paused where `scene` is posed: its animation and time, or the start of its first.
    pub fn of(scene: &crate::model::scene::Scene) -> Self {
        let Some(animated) = &scene.animation else { return Self::default() };
        let (animation, t) = animated.posed.unwrap_or((0, animated.animations.first().map_or(0.0, |a| a.start)));
        Self { animation, t, ..Self::default() }
    }

    pub fn is_playing(&self) -> bool {
        self.playing_since.is_some()
    }

    pub fn play(&mut self) {
        self.playing_since = Some((std::time::Instant::now(), self.t));
    }

    pub fn pause(&mut self) {
        self.playing_since = None;
    }

    /// Advances a playing timeline to now over `info`'s span (looping or stopping at the end); the time to
    /// pose, when it changed.
    pub fn advance(&mut self, info: &AnimationInfo) -> Option<f64> {
        let (since, from) = self.playing_since?;
        Some(self.step(info, from, since.elapsed().as_secs_f64()))
    }

    /// The time `wall` seconds of playing after time `from`, kept as the timeline's.
    fn step(&mut self, info: &AnimationInfo, from: f64, wall: f64) -> f64 {
        let span = (info.end - info.start).max(0.0);
        let t = from + wall * self.speed;
        self.t = if span <= 0.0 {
            info.start
        } else if self.looping {
            info.start + (t - info.start).rem_euclid(span)
        } else {
            let end = if self.speed < 0.0 { info.start } else { info.end };
            if (self.speed >= 0.0 && t >= info.end) || (self.speed < 0.0 && t <= info.start) {
                self.playing_since = None;
                end
            } else {
                t
            }
        };
        self.t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_timeline_loops_or_stops_at_the_end_at_its_speed() {
        let info = AnimationInfo { name: "walk".into(), start: 1.0, end: 3.0 };
        let mut timeline = Timeline { speed: 2.0, ..Timeline::default() };
        // 1.5 s of wall clock at twice the speed from 1 s: 4 s, which loops to 2 s.
        assert!((timeline.step(&info, 1.0, 1.5) - 2.0).abs() < 1e-12);
        timeline.looping = false;
        timeline.play();
        assert_eq!(timeline.step(&info, 1.0, 1.5), 3.0);
        assert!(!timeline.is_playing(), "stopped at the end");
        let backwards = &mut Timeline { speed: -1.0, looping: false, ..Timeline::default() };
        backwards.play();
        assert_eq!(backwards.step(&info, 2.0, 5.0), 1.0);
        assert!(!backwards.is_playing());
    }
}
