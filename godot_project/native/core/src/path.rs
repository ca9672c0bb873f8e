//! Steering: the ground track the trunk follows and how the straight-track KGTS is laid on it
//! (docs/kgts-runtime.md "Steering"; the Python reference `kgts/path.py`, formula by formula:
//! `tests/vectors/` hold both to 1e-9).
//!
//! A `Path` is pieces of constant curvature over arc length, committed `lookahead` metres
//! ahead of the root at curvature breakpoints (every `step` seconds: the command in force
//! then), so a point's mapping never changes once used. `Steering` turns timed steering
//! commands into those breakpoints.

use std::collections::VecDeque;

use crate::library::SteerSettings;
use crate::pose::sin_cos;

/// One piece: from arc length `s`, at (x, y) heading `psi`, curvature `kappa`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    s: f64,
    x: f64,
    y: f64,
    psi: f64,
    kappa: f64,
}

/// The chord of an arc of length d turning by kd (`_chord`).
fn chord(kd: f64, d: f64) -> f64 {
    let h = 0.5 * kd;
    if h.abs() < 1e-6 {
        d * (1.0 - h * h / 6.0)
    } else {
        d * h.sin() / h
    }
}

/// The ground track (`Path`): the first piece is straight along x from the origin and
/// extends backwards.
#[derive(Debug, Clone)]
pub struct Path {
    pieces: Vec<Piece>,
    /// pieces dropped from the front (old ones no pose can reach any more)
    dropped: usize,
}

impl Default for Path {
    fn default() -> Self {
        Path {
            pieces: vec![Piece {
                s: 0.0,
                x: 0.0,
                y: 0.0,
                psi: 0.0,
                kappa: 0.0,
            }],
            dropped: 0,
        }
    }
}

impl Path {
    /// A new piece of curvature `kappa` from arc length `s` (>= the last start).
    pub fn add(&mut self, s: f64, kappa: f64) {
        let last = *self.pieces.last().expect("a piece");
        debug_assert!(s >= last.s, "path pieces in order");
        if kappa == last.kappa {
            return;
        }
        if s == last.s && self.pieces.len() + self.dropped > 1 {
            self.pieces.last_mut().expect("a piece").kappa = kappa;
            return;
        }
        let (x, y, psi) = self.at(s);
        self.pieces.push(Piece {
            s,
            x,
            y,
            psi,
            kappa,
        });
    }

    /// Forgets pieces that end before arc length `s` (keeps the one covering it).
    pub fn forget_before(&mut self, s: f64) {
        let i = self.pieces.partition_point(|p| p.s <= s);
        if i > 1 {
            self.pieces.drain(..i - 1);
            self.dropped += i - 1;
        }
    }

    /// (x, y, heading) at arc length `s`.
    pub fn at(&self, s: f64) -> (f64, f64, f64) {
        let i = self.pieces.partition_point(|p| p.s <= s).max(1) - 1;
        let p = &self.pieces[i];
        let d = s - p.s;
        let kd = p.kappa * d;
        let c = chord(kd, d);
        let (sm, cm) = sin_cos(p.psi + 0.5 * kd);
        (p.x + c * cm, p.y + c * sm, p.psi + kd)
    }

    /// A track point (x along, y left) on the ground: C(x) + y n(x) (`bend`).
    pub fn bend(&self, x: f64, y: f64) -> (f64, f64) {
        let (cx, cy, psi) = self.at(x);
        let (sp, cp) = sin_cos(psi);
        (cx - y * sp, cy + y * cp)
    }

    /// (origin x, origin y, heading, mean curvature) of the trunk whose root is at track x
    /// `root_x`: the chord between the path under its hips and under its shoulders.
    pub fn trunk_frame(&self, root_x: f64, x_fore: f64, x_hind: f64) -> (f64, f64, f64, f64) {
        let (fx, fy, fpsi) = self.at(root_x + x_fore);
        let (hx, hy, hpsi) = self.at(root_x + x_hind);
        let heading = (fy - hy).atan2(fx - hx);
        let mid = 0.5 * (x_fore + x_hind);
        let ox = 0.5 * (fx + hx) - mid * heading.cos();
        let oy = 0.5 * (fy + hy) - mid * heading.sin();
        (ox, oy, heading, (fpsi - hpsi) / (x_fore - x_hind))
    }
}

/// Roll (rad, left side up +) of a body leaning into a turn of curvature `kappa` (`lean`).
pub fn lean(v: f64, kappa: f64, gravity: f64) -> f64 {
    -(v * v * kappa / gravity).atan()
}

impl SteerSettings {
    /// The tightest curvature at speed v (1/m).
    pub fn kappa_max(&self, v: f64) -> f64 {
        1.0 / self.min_radius.max(v * v / self.lateral_accel)
    }
}

/// Timed steering commands and the breakpoints made of them so far (`steer_curvature`).
#[derive(Debug, Clone, Default)]
pub struct Steering {
    events: VecDeque<(f64, f64)>,
    started: bool,
    t: f64,
    kappa: f64,
    command: f64,
    last_event: f64,
}

impl Steering {
    /// Queues a command (-1 full right .. 1 full left) at time `t` (in order, not before
    /// the breakpoints made so far).
    pub fn push(&mut self, t: f64, command: f64) -> Result<(), String> {
        if !command.is_finite() || command.abs() > 1.0 {
            return Err(format!("a steer command must be in [-1, 1], got {command}"));
        }
        let done = if self.started {
            self.t
        } else {
            f64::NEG_INFINITY
        };
        let after = done.max(self.last_event);
        if t < after {
            return Err(format!(
                "steer events must come in time order (event at {t} s after {after} s)"
            ));
        }
        self.last_event = t;
        self.events.push_back((t, command));
        Ok(())
    }

    /// The command in force at the last breakpoint.
    pub fn command(&self) -> f64 {
        self.command
    }

    /// The curvature at the last breakpoint (1/m).
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Extends `path` with every breakpoint up to time `until`; `v_x(t)`: the clock's speed
    /// and root x at t.
    pub fn extend(
        &mut self,
        st: &SteerSettings,
        until: f64,
        path: &mut Path,
        v_x: impl Fn(f64) -> (f64, f64),
    ) {
        if !self.started {
            while self.events.front().is_some_and(|e| e.0 <= 0.0) {
                self.command = self.events.pop_front().expect("checked").1;
            }
            self.started = true;
            self.t = 0.0;
            self.kappa = 0.0;
        }
        loop {
            let next = ((self.t / st.step + 1e-9).floor() + 1.0) * st.step;
            if next > until {
                break;
            }
            let dt = next - self.t;
            self.t = next;
            while self.events.front().is_some_and(|e| e.0 <= self.t) {
                self.command = self.events.pop_front().expect("checked").1;
            }
            let (v, x) = v_x(self.t);
            let kmax = st.kappa_max(v);
            let target = self.command.clamp(-1.0, 1.0) * kmax;
            let dk = kmax * dt / st.ramp;
            self.kappa += (target - self.kappa).clamp(-dk, dk);
            path.add(x + st.lookahead, self.kappa);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_closes_on_itself() {
        let mut p = Path::default();
        let r = 5.0;
        p.add(1.0, 1.0 / r);
        let (x, y, psi) = p.at(1.0 + 2.0 * std::f64::consts::PI * r);
        assert!((x - 1.0).abs() < 1e-12 && y.abs() < 1e-12, "{x} {y}");
        assert!((psi - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        // a quarter turn: centre (1, r)
        let (x, y, _) = p.at(1.0 + 0.5 * std::f64::consts::PI * r);
        assert!(
            (x - (1.0 + r)).abs() < 1e-12 && (y - r).abs() < 1e-12,
            "{x} {y}"
        );
    }

    #[test]
    fn straight_paths_are_the_track() {
        let p = Path::default();
        assert_eq!(p.bend(3.0, 0.25), (3.0, 0.25));
        let (ox, oy, h, k) = p.trunk_frame(2.0, 0.54, -0.94);
        assert!((ox - 2.0).abs() < 1e-15 && oy == 0.0 && h == 0.0 && k == 0.0);
    }
}
