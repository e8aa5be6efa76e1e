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
    /// When playing: the wall-clock instant of the last advance. Time moves on from `t` by the wall
    /// clock since then times the speed, so a new speed, animation or time takes effect from now.
    playing_since: Option<std::time::Instant>,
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

    /// Plays from the time shown; from the start (or, playing backwards, the end) where a timeline that
    /// does not loop stands at the end it would stop at.
    pub fn play(&mut self, info: &AnimationInfo) {
        if !self.looping && self.speed > 0.0 && self.t >= info.end {
            self.t = info.start;
        } else if !self.looping && self.speed < 0.0 && self.t <= info.start {
            self.t = info.end;
        }
        self.playing_since = Some(std::time::Instant::now());
    }

    pub fn pause(&mut self) {
        self.playing_since = None;
    }

    /// Advances a playing timeline to now over `info`'s span (looping or stopping at the end); the time to
    /// pose, when it changed. An animation without length, or a speed of 0, stops it.
    pub fn advance(&mut self, info: &AnimationInfo) -> Option<f64> {
        let since = self.playing_since?;
        let now = std::time::Instant::now();
        self.playing_since = Some(now);
        let before = self.t;
        let t = self.step(info, (now - since).as_secs_f64());
        (t != before).then_some(t)
    }

    /// The time `wall` seconds of playing after the time shown, kept as the timeline's.
    fn step(&mut self, info: &AnimationInfo, wall: f64) -> f64 {
        let span = info.end - info.start;
        if span.is_nan() || span <= 0.0 || self.speed == 0.0 {
            self.playing_since = None;
            return self.t;
        }
        let t = self.t + wall * self.speed;
        self.t = if self.looping {
            info.start + (t - info.start).rem_euclid(span)
        } else if (self.speed > 0.0 && t >= info.end) || (self.speed < 0.0 && t <= info.start) {
            self.playing_since = None;
            if self.speed > 0.0 {
                info.end
            } else {
                info.start
            }
        } else {
            t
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
        // 1.5 s of wall clock at twice the speed from 1 s: 4 s, which loops to 2 s.
        let mut timeline = Timeline { speed: 2.0, t: 1.0, ..Timeline::default() };
        assert!((timeline.step(&info, 1.5) - 2.0).abs() < 1e-12);
        // A new speed goes on from the time shown.
        timeline.speed = 0.5;
        assert!((timeline.step(&info, 1.0) - 2.5).abs() < 1e-12);
        timeline.looping = false;
        timeline.play(&info);
        assert_eq!(timeline.step(&info, 10.0), 3.0);
        assert!(!timeline.is_playing(), "stopped at the end");
        // Played again at the end, it starts from the beginning.
        timeline.play(&info);
        assert_eq!(timeline.t, 1.0);
        let backwards = &mut Timeline { speed: -1.0, looping: false, t: 2.0, ..Timeline::default() };
        backwards.play(&info);
        assert_eq!(backwards.step(&info, 5.0), 1.0);
        assert!(!backwards.is_playing());
        // An animation without length, or a speed of 0, does not keep posing the same time.
        let still = AnimationInfo { name: "pose".into(), start: 0.0, end: 0.0 };
        let mut timeline = Timeline::default();
        timeline.play(&still);
        assert_eq!(timeline.advance(&still), None);
        assert!(!timeline.is_playing());
        let mut stopped = Timeline { speed: 0.0, ..Timeline::default() };
        stopped.play(&info);
        assert_eq!(stopped.advance(&info), None);
    }
}
