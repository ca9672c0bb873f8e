//! The KGTS state machine over time (thesis §10.3): docs/kgts-runtime.md §5-§8, the Python
//! reference `kgts/runtime.py` and `kgts/plan.py`.
//!
//! One global stage clock sigma(t) in pieces (steady, or a one-cycle ramp of stride frequency
//! and velocity); per-limb schedules of segments (a gait cycle anchored at one of its starts,
//! or one stretched transition cycle); requests looked at only at cycle starts sigma = S k with
//! no change in progress. Time only moves forward (`advance_to`); what lies before the current
//! time is forgotten once it can no longer matter.

use std::collections::VecDeque;
use std::sync::Arc;

use crate::curves::{self, GaitCurves, SharedCache, TransitionCurves};
use crate::library::{AutoCheck, Library, Mode, Settings, LIMBS};
use crate::path::{Path, Steering};
use crate::plan::Plan;
use crate::transition::stage_table;

/// A piece of the global clock from (t0, sigma0, x0): steady (`ramp_t` None) or a one-cycle
/// linear ramp f0 -> f1, v0 -> v1 over `ramp_t` seconds.
#[derive(Debug, Clone, Copy)]
struct Clock {
    t0: f64,
    sigma0: f64,
    x0: f64,
    f0: f64,
    f1: f64,
    v0: f64,
    v1: f64,
    ramp_t: Option<f64>,
}

impl Clock {
    /// (sigma, root x, velocity, stride frequency) at time t (§5, operation order as written).
    fn at(&self, t: f64, s: f64) -> (f64, f64, f64, f64) {
        let tau = t - self.t0;
        match self.ramp_t {
            None => (
                self.sigma0 + s * (self.f0 * tau),
                self.x0 + self.v0 * tau,
                self.v0,
                self.f0,
            ),
            Some(tt) => {
                let sigma = self.sigma0
                    + s * (self.f0 * tau + (self.f1 - self.f0) * tau * tau / (2.0 * tt));
                let x = self.x0 + self.v0 * tau + (self.v1 - self.v0) * tau * tau / (2.0 * tt);
                let v = self.v0 + (self.v1 - self.v0) * tau / tt;
                let f = self.f0 + (self.f1 - self.f0) * tau / tt;
                (sigma, x, v, f)
            }
        }
    }

    fn time_of(&self, sigma: f64, s: f64) -> f64 {
        let d = (sigma - self.sigma0) / s;
        match self.ramp_t {
            None => self.t0 + d / self.f0,
            Some(tt) => {
                self.t0
                    + 2.0 * d
                        / (self.f0
                            + (self.f0 * self.f0 + 2.0 * (self.f1 - self.f0) * d / tt).sqrt())
            }
        }
    }
}

#[derive(Debug, Clone)]
enum SegKind {
    Gait {
        anchor: f64,
        curves: Arc<GaitCurves>,
    },
    Transition {
        stages: f64,
        curves: Arc<TransitionCurves>,
        /// the gait it comes from
        source: usize,
    },
}

#[derive(Debug, Clone)]
struct Segment {
    start: f64,
    gait: usize,
    froude: f64,
    /// the limb's duty factor here (gait: Table 4.2 at the segment's Froude number;
    /// transition: the mean of the two gaits')
    duty: f64,
    kind: SegKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChangeKind {
    Transition,
    Froude,
    Ignored,
}

impl ChangeKind {
    pub fn name(self) -> &'static str {
        match self {
            ChangeKind::Transition => "transition",
            ChangeKind::Froude => "froude",
            ChangeKind::Ignored => "ignored",
        }
    }
}

/// A change the KGTS made (or ignored) at a cycle start.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    pub kind: ChangeKind,
    pub cycle: u64,
    pub sigma: f64,
    pub time: f64,
    pub from: (usize, f64),
    pub to: (usize, f64),
    /// transitions only
    pub stages: [f64; 4],
    /// each limb's switch (sigma); not for ignored
    pub starts: [f64; 4],
    /// sigma when every limb runs the new gait / adjusters; not for ignored
    pub done: f64,
}

/// A control input (§7 "Events").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    /// automatic mode's slider
    Froude(f64),
    /// the Transition button
    Press,
    /// manual mode selects a gait
    Select(usize),
    /// manual mode sets a gait's slider
    Slider(usize, f64),
    /// the heading control (-1 full right .. 1 full left), acting at once (path.rs)
    Steer(f64),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    pub time: f64,
    pub input: Input,
}

#[derive(Debug, Clone)]
struct EventControl {
    slider: f64,
    selected: usize,
    gait_sliders: Vec<f64>,
    latched: Option<(usize, f64)>,
    queue: VecDeque<Event>,
    absorbed: f64,
}

#[derive(Debug, Clone)]
struct PlanControl {
    plan: Plan,
    step: usize,
    count_from: Option<u64>,
    requested_at: Option<u64>,
    end_cycle: Option<u64>,
}

#[derive(Debug, Clone)]
enum Controller {
    Events(EventControl),
    Plan(PlanControl),
}

/// One limb's state in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbFrame {
    pub transition: bool,
    pub gait: usize,
    pub froude: f64,
    /// phase in its gait cycle, or progress through its transition cycle
    pub phase: f64,
    pub stage: f64,
    pub stages: f64,
    pub contact: bool,
}

/// The KGTS at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub time: f64,
    pub sigma: f64,
    pub gait: usize,
    pub froude: f64,
    pub velocity: f64,
    pub stride_frequency: f64,
    pub root_x: f64,
    pub transition: Option<(usize, usize)>,
    pub limbs: [LimbFrame; 4],
    /// the 21 slot values, degrees, published convention
    pub angles: [f64; 21],
}

/// How a run is driven.
#[derive(Debug, Clone)]
pub enum Drive {
    /// inputs and timed events (manual / automatic modes)
    Events,
    /// a plan (automatic mode asked by the plan, §8)
    Plan(Plan),
}

pub struct Kgts {
    lib: Arc<Library>,
    settings: Settings,
    s: f64,
    gait: usize,
    froude: f64,
    clock: Vec<Clock>,
    limbs: [Vec<Segment>; 4],
    state: Vec<(f64, usize, f64)>,
    changes: Vec<Change>,
    busy_until: f64,
    next_cycle: u64,
    controller: Controller,
    cache: SharedCache,
    exact: bool,
    time: f64,
    /// the ground track and the steering commands that bend it (path.rs)
    path: Path,
    steering: Steering,
}

/// `x` modulo `m` (> 0) in [0, m): `fmod`, then `+ m` below 0, to the bit (a zero may come
/// out +0 where `fmod` gave -0, as Python's `%` has it), without the
/// software `fmod` (~90 instructions, 8 calls a horse a frame in a herd, more the longer a
/// gait runs from its anchor). With n = floor(x / m) right, x - n m (one rounding, `mul_add`)
/// is the exact remainder (x >= 0) or the rounded remainder + m (x < 0), what `fmod` and the
/// `+ m` give; where x / m rounded n off by one the result leaves [0, m) and `fmod` decides.
#[inline]
pub(crate) fn floor_mod(x: f64, m: f64) -> f64 {
    if (0.0..m).contains(&x) {
        return x;
    }
    let r = (-(x / m).floor()).mul_add(m, x);
    if (0.0..m).contains(&r) {
        return r;
    }
    let r = x % m;
    if r < 0.0 {
        r + m
    } else {
        r
    }
}

/// Entries kept before the current time before old ones are dropped.
const KEEP: usize = 16;
/// Metres of path kept behind the root (hind plants lie within 3 m of it).
const PATH_KEEP: f64 = 20.0;
/// The longest step one `advance_to` takes (s): a day, about 400 000 cycle starts.
pub const MAX_STEP: f64 = 86_400.0;

fn check_finite(x: f64, what: &str) -> Result<f64, String> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{what} must be finite, got {x}"))
    }
}

impl Kgts {
    /// A run starting at t = 0 at Froude number `froude`: gait `gait`, or (None) the Table 4.1
    /// gait of `froude`; the Froude number is clamped into that gait's slider (a gait given) or
    /// the automatic slider.
    pub fn new(
        lib: Arc<Library>,
        settings: Settings,
        froude: f64,
        gait: Option<usize>,
        cache: SharedCache,
    ) -> Result<Kgts, String> {
        check_finite(froude, "the Froude number")?;
        if let Some(g) = gait {
            if g >= lib.gaits.len() {
                return Err(format!("no gait {g} in the library"));
            }
        }
        let s = settings.stages_per_cycle;
        let g0 = gait.unwrap_or_else(|| lib.gait_for_froude(froude));
        let fr0 = lib.clamp_slider(&settings, gait, froude);
        let f = lib.stride_frequency(settings.stride_frequency, g0, fr0);
        let v = lib.velocity(fr0);
        let curves = curves::gait_curves(&cache, &lib, g0, fr0);
        let limbs = std::array::from_fn(|i| {
            let p = lib.gait(g0).offsets[i];
            let anchor = if p > 0.0 { p - s } else { p };
            vec![Segment {
                start: f64::NEG_INFINITY,
                gait: g0,
                froude: fr0,
                duty: lib.gait(g0).duty(i, fr0),
                kind: SegKind::Gait {
                    anchor,
                    curves: curves.clone(),
                },
            }]
        });
        let gait_sliders = (0..lib.gaits.len())
            .map(|g| {
                let x = if g == g0 { fr0 } else { lib.gait(g).slider[0] };
                lib.clamp_slider(&settings, Some(g), x)
            })
            .collect();
        let controller = Controller::Events(EventControl {
            slider: fr0,
            selected: g0,
            gait_sliders,
            latched: None,
            queue: VecDeque::new(),
            absorbed: 0.0,
        });
        Ok(Kgts {
            lib,
            settings,
            s,
            gait: g0,
            froude: fr0,
            clock: vec![Clock {
                t0: 0.0,
                sigma0: 0.0,
                x0: 0.0,
                f0: f,
                f1: f,
                v0: v,
                v1: v,
                ramp_t: None,
            }],
            limbs,
            state: vec![(f64::NEG_INFINITY, g0, fr0)],
            changes: Vec::new(),
            busy_until: 0.0,
            next_cycle: 0,
            controller,
            cache,
            exact: false,
            time: 0.0,
            path: Path::default(),
            steering: Steering::default(),
        })
    }

    /// A run driven by `plan`: starts in step 1's gait and Froude number (§8).
    pub fn with_plan(
        lib: Arc<Library>,
        settings: Settings,
        plan: Plan,
        cache: SharedCache,
    ) -> Result<Kgts, String> {
        let first = plan.steps.first().ok_or("a plan needs at least one step")?;
        let mut k = Kgts::new(lib, settings, first.froude, Some(first.gait), cache)?;
        k.controller = Controller::Plan(PlanControl {
            plan,
            step: 0,
            count_from: Some(0),
            requested_at: None,
            end_cycle: None,
        });
        Ok(k)
    }

    pub fn library(&self) -> &Arc<Library> {
        &self.lib
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Mode and automatic check may change during a run: used from the next cycle start; a
    /// latched press is dropped (it was made under the other rules).
    pub fn set_mode(&mut self, mode: Mode, check: AutoCheck) {
        if self.settings.mode != mode || self.settings.auto_check != check {
            self.settings.mode = mode;
            self.settings.auto_check = check;
            if let Controller::Events(c) = &mut self.controller {
                c.latched = None;
            }
        }
    }

    /// Reference (AST) evaluation instead of the compiled sums of sinusoids.
    pub fn set_exact(&mut self, exact: bool) {
        self.exact = exact;
    }

    pub fn exact(&self) -> bool {
        self.exact
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn gait(&self) -> usize {
        self.gait
    }

    pub fn froude(&self) -> f64 {
        self.froude
    }

    pub fn busy_until(&self) -> f64 {
        self.busy_until
    }

    pub fn changes(&self) -> &[Change] {
        &self.changes
    }

    pub fn is_plan(&self) -> bool {
        matches!(self.controller, Controller::Plan(_))
    }

    /// (current step, end cycle once the last step's cycles have run)
    pub fn plan_progress(&self) -> Option<(usize, Option<u64>)> {
        match &self.controller {
            Controller::Plan(p) => Some((p.step, p.end_cycle)),
            Controller::Events(_) => None,
        }
    }

    pub fn plan(&self) -> Option<&Plan> {
        match &self.controller {
            Controller::Plan(p) => Some(&p.plan),
            Controller::Events(_) => None,
        }
    }

    /// (automatic slider, selected gait, manual sliders per gait) as absorbed so far.
    pub fn controls(&self) -> Option<(f64, usize, &[f64])> {
        match &self.controller {
            Controller::Events(c) => Some((c.slider, c.selected, &c.gait_sliders)),
            Controller::Plan(_) => None,
        }
    }

    /// Time at which the clock reaches stage `sigma` (as far as processed).
    pub fn time_of(&self, sigma: f64) -> f64 {
        let i = self.clock.partition_point(|c| c.sigma0 <= sigma).max(1) - 1;
        self.clock[i].time_of(sigma, self.s)
    }

    /// Queues a timed input (times in order, not before what has been absorbed).
    pub fn push(&mut self, event: Event) -> Result<(), String> {
        if let Input::Steer(command) = event.input {
            // steering acts outside the cycle-start machinery, plans included
            if !event.time.is_finite() || event.time < 0.0 {
                return Err(format!(
                    "event time must be finite and >= 0, got {}",
                    event.time
                ));
            }
            return self.steering.push(event.time, command);
        }
        let Controller::Events(c) = &mut self.controller else {
            return Err("this run is driven by a plan, not by inputs".into());
        };
        if !event.time.is_finite() || event.time < 0.0 {
            return Err(format!(
                "event time must be finite and >= 0, got {}",
                event.time
            ));
        }
        let last = c
            .queue
            .back()
            .map_or(c.absorbed, |e| e.time)
            .max(c.absorbed);
        if event.time < last {
            return Err(format!(
                "events must come in time order (event at {} s after {} s)",
                event.time, last
            ));
        }
        match event.input {
            Input::Froude(f) | Input::Slider(_, f) => {
                check_finite(f, "the Froude number")?;
            }
            _ => {}
        }
        match event.input {
            Input::Select(g) | Input::Slider(g, _) if g >= self.lib.gaits.len() => {
                return Err(format!("no gait {g} in the library"));
            }
            _ => {}
        }
        c.queue.push_back(event);
        Ok(())
    }

    /// An input at the current time (what a timed event at this time does).
    pub fn input(&mut self, input: Input) -> Result<(), String> {
        if let Input::Steer(_) = input {
            // it acts at the next breakpoint after now
            return self.push(Event {
                time: self.time,
                input,
            });
        }
        self.push(Event {
            time: self.time,
            input,
        })?;
        let t = self.time;
        self.absorb(t);
        Ok(())
    }

    fn absorb(&mut self, until: f64) {
        let lib = &self.lib;
        let settings = &self.settings;
        let Controller::Events(c) = &mut self.controller else {
            return;
        };
        while c.queue.front().is_some_and(|e| e.time <= until) {
            let e = c.queue.pop_front().expect("checked");
            c.absorbed = e.time;
            match e.input {
                Input::Froude(f) => c.slider = lib.clamp_slider(settings, None, f),
                Input::Select(g) => c.selected = g,
                Input::Slider(g, f) => c.gait_sliders[g] = lib.clamp_slider(settings, Some(g), f),
                Input::Steer(_) => {}
                Input::Press => {
                    if settings.mode == Mode::Manual {
                        c.latched = Some((c.selected, c.gait_sliders[c.selected]));
                    } else if settings.auto_check == AutoCheck::Button {
                        c.latched = Some((lib.gait_for_froude(c.slider), c.slider));
                    }
                }
            }
        }
    }

    fn request(&mut self, cycle: u64) -> Option<(usize, f64)> {
        match &mut self.controller {
            Controller::Events(c) => {
                if self.settings.mode == Mode::Automatic
                    && self.settings.auto_check == AutoCheck::CycleStart
                {
                    Some((self.lib.gait_for_froude(c.slider), c.slider))
                } else {
                    c.latched.take()
                }
            }
            Controller::Plan(p) => {
                let from = *p.count_from.get_or_insert(cycle);
                if cycle - from < p.plan.steps[p.step].cycles {
                    return None;
                }
                if p.step + 1 == p.plan.steps.len() {
                    p.end_cycle.get_or_insert(cycle);
                    return None;
                }
                p.step += 1;
                p.requested_at = Some(cycle);
                let next = &p.plan.steps[p.step];
                Some((next.gait, next.froude))
            }
        }
    }

    fn started(&mut self, cycle: u64, change: Option<ChangeKind>) {
        if let Controller::Plan(p) = &mut self.controller {
            if p.requested_at != Some(cycle) {
                return;
            }
            // a real change: count once it has completed; nothing to do: count from now
            p.count_from = match change {
                Some(ChangeKind::Transition | ChangeKind::Froude) => None,
                _ => Some(cycle),
            };
        }
    }

    /// Processes every cycle start up to time `t` (>= the current time, at most
    /// `MAX_STEP` seconds ahead) and moves there.
    pub fn advance_to(&mut self, t: f64) -> Result<(), String> {
        if !t.is_finite() || t < self.time {
            return Err(format!(
                "time must be finite and not before the current time {} s, got {t}",
                self.time
            ));
        }
        if t - self.time > MAX_STEP {
            return Err(format!(
                "cannot advance {} s in one call (at most {MAX_STEP} s: every cycle start on the way is processed)",
                t - self.time
            ));
        }
        loop {
            let k = self.next_cycle;
            let sk = self.s * k as f64;
            let tk = self.time_of(sk);
            if tk > t {
                break;
            }
            self.absorb(tk);
            if sk >= self.busy_until {
                let req = self.request(k);
                let change = req.and_then(|r| self.apply(r, k, sk, tk));
                self.started(k, change);
            }
            self.next_cycle = k + 1;
        }
        self.time = t;
        // inputs up to now may be absorbed early: they only matter at the next cycle start
        self.absorb(t);
        let (clock, s) = (&self.clock, self.s);
        self.steering
            .extend(&self.settings.steering, t, &mut self.path, |u| {
                let i = clock.partition_point(|c| c.t0 <= u).max(1) - 1;
                let (_, x, v, _) = clock[i].at(u, s);
                (v, x)
            });
        self.forget();
        Ok(())
    }

    /// The ground track so far (path.rs).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The steering command in force, the path's curvature at the last breakpoint and the
    /// curvature the command asks for at the current speed (1/m; `Kgts.steer_at`).
    pub fn steering(&self) -> (f64, f64, f64) {
        let c = self.steering.command();
        let v = self.velocity_at(self.time);
        (
            c,
            self.steering.kappa(),
            c * self.settings.steering.kappa_max(v),
        )
    }

    /// The trunk's speed at time `t` (m/s).
    pub fn velocity_at(&self, t: f64) -> f64 {
        self.sigma_at(t).2
    }

    fn apply(&mut self, req: (usize, f64), k: u64, sigma_f: f64, t_f: f64) -> Option<ChangeKind> {
        let (gait, froude) = req;
        let lib = self.lib.clone();
        let src = (self.gait, self.froude);
        if gait == self.gait && froude == self.froude {
            return None;
        }
        if gait != self.gait && !lib.adjacent(self.gait, gait) {
            let repeat = self
                .changes
                .last()
                .is_some_and(|c| c.kind == ChangeKind::Ignored && c.to == (gait, froude));
            if !repeat {
                self.changes.push(Change {
                    kind: ChangeKind::Ignored,
                    cycle: k,
                    sigma: sigma_f,
                    time: t_f,
                    from: src,
                    to: (gait, froude),
                    stages: [0.0; 4],
                    starts: [0.0; 4],
                    done: 0.0,
                });
            }
            return Some(ChangeKind::Ignored);
        }
        let kind = if gait == self.gait {
            ChangeKind::Froude
        } else {
            ChangeKind::Transition
        };
        let s = self.s;
        let stages = if kind == ChangeKind::Transition {
            stage_table(&lib.gait(self.gait).offsets, &lib.gait(gait).offsets, s)
        } else {
            [0.0; 4]
        };
        let tcurves = (kind == ChangeKind::Transition).then(|| {
            curves::transition(
                &self.cache,
                &lib,
                src,
                (gait, froude),
                self.settings.transition_samples,
            )
        });
        let gcurves = curves::gait_curves(&self.cache, &lib, gait, froude);
        let mut starts = [0.0; 4];
        let mut done = sigma_f + s;
        for (limb, segs) in self.limbs.iter_mut().enumerate() {
            let anchor = match segs.last().map(|seg| &seg.kind) {
                Some(SegKind::Gait { anchor, .. }) => *anchor,
                _ => unreachable!("a schedule ends in a gait segment"),
            };
            let mut next = anchor + s * ((sigma_f - anchor) / s).ceil();
            starts[limb] = next;
            if let Some(tc) = &tcurves {
                let n = stages[limb];
                // a stance as long as a gait cycle's (d S stages), a stretched cycle
                // lengthening the swing (runtime doc §6)
                let d =
                    0.5 * (lib.gait(src.0).duty(limb, src.1) + lib.gait(gait).duty(limb, froude));
                segs.push(Segment {
                    start: next,
                    gait,
                    froude,
                    duty: d.min(d * s / n),
                    kind: SegKind::Transition {
                        stages: n,
                        curves: tc.clone(),
                        source: src.0,
                    },
                });
                next += n;
                done = done.max(next);
            }
            segs.push(Segment {
                start: next,
                gait,
                froude,
                duty: lib.gait(gait).duty(limb, froude),
                kind: SegKind::Gait {
                    anchor: next,
                    curves: gcurves.clone(),
                },
            });
        }
        // the clock: hold to sigma_F, one-cycle ramp, then hold the new values
        let last = *self.clock.last().expect("a clock");
        let x_f = last.at(t_f, s).1;
        let (f0, f1) = (
            last.f1,
            lib.stride_frequency(self.settings.stride_frequency, gait, froude),
        );
        let (v0, v1) = (last.v1, lib.velocity(froude));
        let tt = 2.0 / (f0 + f1);
        let ramp = Clock {
            t0: t_f,
            sigma0: sigma_f,
            x0: x_f,
            f0,
            f1,
            v0,
            v1,
            ramp_t: Some(tt),
        };
        let x_end = ramp.at(t_f + tt, s).1;
        self.clock.push(ramp);
        self.clock.push(Clock {
            t0: t_f + tt,
            sigma0: sigma_f + s,
            x0: x_end,
            f0: f1,
            f1,
            v0: v1,
            v1,
            ramp_t: None,
        });
        self.gait = gait;
        self.froude = froude;
        self.state.push((sigma_f, gait, froude));
        self.busy_until = done;
        self.changes.push(Change {
            kind,
            cycle: k,
            sigma: sigma_f,
            time: t_f,
            from: src,
            to: (gait, froude),
            stages,
            starts,
            done,
        });
        Some(kind)
    }

    /// Drops clock pieces, segments and states that end before the current time (they can no
    /// longer be sampled: time only goes forward).
    fn forget(&mut self) {
        let t = self.time;
        // plants and the trunk reach at most a few metres behind the root
        self.path.forget_before(self.sigma_at(t).1 - PATH_KEEP);
        if self.clock.len() > KEEP {
            let i = self.clock.partition_point(|c| c.t0 <= t).max(1) - 1;
            // keep two pieces before the current one: time_of(sigma) looks up by sigma, and a
            // plant looks back to its touchdown (at most one ramp ago)
            let cut = i.saturating_sub(2);
            self.clock.drain(..cut);
        }
        let sigma = self.sigma_at(t).0;
        for segs in self.limbs.iter_mut() {
            if segs.len() > KEEP {
                // one before the current: a plant looks back to its touchdown (planting.rs)
                let i = segs.partition_point(|s| s.start <= sigma).max(1) - 1;
                segs.drain(..i.saturating_sub(1));
            }
        }
        if self.state.len() > KEEP {
            let i = self.state.partition_point(|s| s.0 <= sigma).max(1) - 1;
            self.state.drain(..i);
        }
    }

    fn sigma_at(&self, t: f64) -> (f64, f64, f64, f64) {
        let i = self.clock.partition_point(|c| c.t0 <= t).max(1) - 1;
        self.clock[i].at(t, self.s)
    }

    fn transition_at(&self, sigma: f64) -> Option<(usize, usize)> {
        // changes do not overlap (each starts at or after the previous one's done)
        for c in self.changes.iter().rev() {
            if c.kind == ChangeKind::Ignored || c.sigma > sigma {
                continue;
            }
            if c.kind == ChangeKind::Transition && sigma < c.done {
                return Some((c.from.0, c.to.0));
            }
            return None;
        }
        None
    }

    /// The frame at the current time.
    pub fn frame(&self) -> Frame {
        let mut angles = [0.0; 21];
        let mut limbs = [LimbFrame {
            transition: false,
            gait: 0,
            froude: 0.0,
            phase: 0.0,
            stage: 0.0,
            stages: 0.0,
            contact: false,
        }; 4];
        let (sigma, root_x, velocity, stride_frequency) = self.sigma_at(self.time);
        for (limb, out) in limbs.iter_mut().enumerate() {
            // the limb's group of slots (FL's includes the neck and head)
            let segs = &self.limbs[limb];
            let i = segs.partition_point(|s| s.start <= sigma).max(1) - 1;
            let seg = &segs[i];
            *out = match &seg.kind {
                SegKind::Gait { anchor, curves } => {
                    let r = floor_mod(sigma - anchor, self.s);
                    let u = r / self.s;
                    curves.eval_group(&self.lib, limb, u, self.exact, &mut angles);
                    LimbFrame {
                        transition: false,
                        gait: seg.gait,
                        froude: seg.froude,
                        phase: u,
                        stage: u * self.s,
                        stages: self.s,
                        contact: u < seg.duty,
                    }
                }
                SegKind::Transition { stages, curves, .. } => {
                    let u = (sigma - seg.start) / stages;
                    curves.eval_group(limb, u, &mut angles);
                    LimbFrame {
                        transition: true,
                        gait: seg.gait,
                        froude: seg.froude,
                        phase: u,
                        stage: u * stages,
                        stages: *stages,
                        contact: u < seg.duty,
                    }
                }
            };
        }
        let j = self.state.partition_point(|s| s.0 <= sigma).max(1) - 1;
        let (_, gait, froude) = self.state[j];
        Frame {
            time: self.time,
            sigma,
            gait,
            froude,
            velocity,
            stride_frequency,
            root_x,
            transition: self.transition_at(sigma),
            limbs,
            angles,
        }
    }

    /// The limbs' names, for callers that print frames.
    pub fn limb_names() -> [&'static str; 4] {
        LIMBS
    }

    // ---- a limb's cycles (planting, `planting.rs`; kgts/runtime.py `limb_cycles` ...) ----

    fn segment_at(&self, limb: usize, sigma: f64) -> &Segment {
        let segs = &self.limbs[limb];
        let i = segs.partition_point(|s| s.start <= sigma).max(1) - 1;
        &segs[i]
    }

    /// The limb's current cycle at stage `sigma`: (touchdown, end of the contact flag, next
    /// touchdown), in stages.
    pub fn limb_cycle(&self, limb: usize, sigma: f64) -> (f64, f64, f64) {
        let seg = self.segment_at(limb, sigma);
        match &seg.kind {
            SegKind::Gait { anchor, .. } => {
                let a = anchor + self.s * ((sigma - anchor) / self.s).floor();
                (a, a + seg.duty * self.s, a + self.s)
            }
            SegKind::Transition { stages, .. } => {
                (seg.start, seg.start + seg.duty * stages, seg.start + stages)
            }
        }
    }

    /// The limb's slot group evaluated at stage `at` within the cycle running at stage
    /// `now` (`end`: at that cycle's end, u = 1), written into `out`.
    pub fn limb_angles_at(&self, limb: usize, at: f64, now: f64, end: bool, out: &mut [f64; 21]) {
        let seg = self.segment_at(limb, now);
        match &seg.kind {
            SegKind::Gait { anchor, curves } => {
                let u = if end {
                    1.0
                } else {
                    let r = floor_mod(at - anchor, self.s);
                    r / self.s
                };
                curves.eval_group(&self.lib, limb, u, self.exact, out);
            }
            SegKind::Transition { stages, curves, .. } => {
                let u = if end { 1.0 } else { (at - seg.start) / stages };
                curves.eval_group(limb, u, out);
            }
        }
    }

    /// The gaits' trunk curves (heave m; pitch, roll, tuck degrees) in the fore-left cycle's
    /// phase at stage `sigma`, blended (smoothstep) across a transition cycle.
    pub fn trunk_at(&self, sigma: f64) -> [f64; 4] {
        let seg = self.segment_at(0, sigma);
        match &seg.kind {
            SegKind::Gait { anchor, .. } => {
                let r = floor_mod(sigma - anchor, self.s);
                self.lib.gait(seg.gait).trunk_values(r / self.s)
            }
            SegKind::Transition { stages, source, .. } => {
                let u = (sigma - seg.start) / stages;
                let a = self.lib.gait(*source).trunk_values(u);
                let b = self.lib.gait(seg.gait).trunk_values(u);
                let w = u * u * (3.0 - 2.0 * u);
                [
                    a[0] + (b[0] - a[0]) * w,
                    a[1] + (b[1] - a[1]) * w,
                    a[2] + (b[2] - a[2]) * w,
                    a[3] + (b[3] - a[3]) * w,
                ]
            }
        }
    }

    /// The trunk's forward travel at time `t` (before 0 the first clock piece runs back).
    pub fn root_x_at(&self, t: f64) -> f64 {
        let i = self.clock.partition_point(|c| c.t0 <= t).max(1) - 1;
        self.clock[i].at(t, self.s).1
    }

    /// Stages per cycle.
    pub fn stages_per_cycle(&self) -> f64 {
        self.s
    }
}

// ------------------------------------------------------------------------- JSON forms

fn limb_map(values: &[f64; 4]) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (i, limb) in LIMBS.iter().enumerate() {
        m.insert(limb.to_string(), values[i].into());
    }
    serde_json::Value::Object(m)
}

impl Change {
    /// The vectors' change form (tests/vectors/README.md).
    pub fn to_json(&self, lib: &Library) -> serde_json::Value {
        let name = |g: usize| lib.gait(g).name.clone();
        let mut m = serde_json::Map::new();
        m.insert("kind".into(), self.kind.name().into());
        m.insert("cycle".into(), self.cycle.into());
        m.insert("sigma".into(), self.sigma.into());
        m.insert("time".into(), self.time.into());
        m.insert(
            "from".into(),
            serde_json::json!({"gait": name(self.from.0), "froude": self.from.1}),
        );
        m.insert(
            "to".into(),
            serde_json::json!({"gait": name(self.to.0), "froude": self.to.1}),
        );
        if self.kind != ChangeKind::Ignored {
            m.insert("starts".into(), limb_map(&self.starts));
            m.insert("done".into(), self.done.into());
        }
        if self.kind == ChangeKind::Transition {
            m.insert("stages".into(), limb_map(&self.stages));
        }
        serde_json::Value::Object(m)
    }
}

impl Frame {
    /// The vectors' frame form (tests/vectors/README.md).
    pub fn to_json(&self, lib: &Library) -> serde_json::Value {
        let name = |g: usize| lib.gait(g).name.clone();
        let mut limbs = serde_json::Map::new();
        for (i, limb) in LIMBS.iter().enumerate() {
            let l = &self.limbs[i];
            limbs.insert(
                limb.to_string(),
                serde_json::json!([
                    if l.transition { "transition" } else { "gait" },
                    name(l.gait),
                    l.froude,
                    l.phase,
                    l.stage,
                    l.stages,
                    l.contact
                ]),
            );
        }
        serde_json::json!({
            "time": self.time, "sigma": self.sigma, "gait": name(self.gait),
            "froude": self.froude, "velocity": self.velocity,
            "stride_frequency": self.stride_frequency, "root_x": self.root_x,
            "transition": self.transition.map(|(a, b)| serde_json::json!({"from": name(a), "to": name(b)})),
            "limbs": limbs,
            "angles": self.angles.to_vec(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::floor_mod;

    /// What `floor_mod` replaces: `fmod`, then `+ m` below 0.
    fn by_fmod(x: f64, m: f64) -> f64 {
        let r = x % m;
        if r < 0.0 {
            r + m
        } else {
            r
        }
    }

    /// the same bits, or both zero
    fn same(x: f64, m: f64) {
        let (a, b) = (floor_mod(x, m), by_fmod(x, m));
        assert!(
            a.to_bits() == b.to_bits() || a == 0.0 && b == 0.0,
            "{x} mod {m}: {a} {b}"
        );
    }

    #[test]
    fn floor_mod_is_fmod_to_the_bit() {
        // cycle lengths of 100 stages and odd ones; phases from far behind to a day ahead,
        // on and next to multiples of the cycle (where x / m rounds to the wrong integer)
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for m in [100.0, 1.0, 0.1, 37.25, 99.999_999_999_99, 1e-3] {
            for k in -2000..2000 {
                let base = k as f64 * m;
                for x in [
                    base,
                    f64::from_bits(base.to_bits() + 1),
                    f64::from_bits(base.to_bits().wrapping_sub(1)),
                ] {
                    same(x, m);
                }
            }
            for _ in 0..200_000 {
                let x = (next() - 0.3) * 8.64e6 * next().powi(3);
                same(x, m);
            }
        }
    }
}
