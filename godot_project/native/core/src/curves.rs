//! A gait's adjusted curves at one Froude number, ready to evaluate per limb (runtime doc §1).
//!
//! Two evaluations give the same values within 1e-11 (tested against each other and, both, on
//! `tests/vectors/`): the reference walks the ASTs (gait + adjuster, the documented operation
//! order); the fast one uses each slot's gait + adjuster collapsed into one sum of sinusoids of
//! whole harmonics (`expr::to_series`), so that a limb's slots share one `sin_cos` and a
//! recurrence. A slot whose curves are not such a sum (or do not agree with the reference at
//! check points) is evaluated by the reference.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::expr::{each_harmonic, to_series, Series};
use crate::library::{Library, SLOT_LIMB};
use crate::transition::{transition_curves, Piecewise};

/// Slots per schedule group: the limbs FL, FR, HL, HR; the neck and head run on FL's
/// schedule, so they are in FL's group.
pub const GROUP_SLOTS: [&[usize]; 4] = [
    &[0, 1, 2, 3, 4, 18, 19, 20],
    &[5, 6, 7, 8, 9],
    &[10, 11, 12, 13],
    &[14, 15, 16, 17],
];
/// Most slots in a group.
const WIDTH: usize = 8;

/// One group's compiled slots, coefficients harmonic-major so that the slots of a group are
/// summed side by side (each slot's own sum still runs offset, k = 1, 2, ...).
#[derive(Debug)]
struct GroupSeries {
    /// the group's slots with a compiled form (index into GROUP_SLOTS[g] order)
    slots: Vec<usize>,
    offset: [f64; WIDTH],
    sin: Vec<[f64; WIDTH]>,
    cos: Vec<[f64; WIDTH]>,
    /// slots evaluated by the reference
    exact: Vec<usize>,
}

#[derive(Debug)]
pub struct GaitCurves {
    pub gait: usize,
    pub froude: f64,
    groups: Vec<GroupSeries>,
}

impl GaitCurves {
    pub fn new(lib: &Library, gait: usize, froude: f64) -> GaitCurves {
        let g = lib.gait(gait);
        let compiled: Vec<Option<Series>> = (0..21)
            .map(|slot| {
                let s = match (
                    to_series(g.motion.slot(slot), froude),
                    to_series(g.adjuster.slot(slot), froude),
                ) {
                    (Some(a), Some(b)) => Some(a.add(&b, 1.0)),
                    _ => None,
                };
                // keep it only where it agrees with the reference; 1e-10 leaves a wide
                // margin inside the vectors' 1e-9
                s.filter(|s| s.agrees_with(|t| g.adjusted(slot, t, froude), 1e-10))
            })
            .collect();
        let groups = GROUP_SLOTS
            .iter()
            .map(|slots| {
                let mut gs = GroupSeries {
                    slots: Vec::new(),
                    offset: [0.0; WIDTH],
                    sin: Vec::new(),
                    cos: Vec::new(),
                    exact: Vec::new(),
                };
                let k = slots
                    .iter()
                    .filter_map(|&s| compiled[s].as_ref().map(Series::harmonics))
                    .max()
                    .unwrap_or(0);
                gs.sin = vec![[0.0; WIDTH]; k];
                gs.cos = vec![[0.0; WIDTH]; k];
                for &s in slots.iter() {
                    match &compiled[s] {
                        Some(series) => {
                            let j = gs.slots.len();
                            gs.slots.push(s);
                            gs.offset[j] = series.offset;
                            for (h, (a, b)) in series.sin.iter().zip(&series.cos).enumerate() {
                                gs.sin[h][j] = *a;
                                gs.cos[h][j] = *b;
                            }
                        }
                        None => gs.exact.push(s),
                    }
                }
                gs
            })
            .collect();
        GaitCurves {
            gait,
            froude,
            groups,
        }
    }

    /// Whether every slot has the fast form.
    pub fn all_fast(&self) -> bool {
        self.groups.iter().all(|g| g.exact.is_empty())
    }

    /// Values of the group's slots at `phase` into `out` (indexed by slot).
    pub fn eval_group(
        &self,
        lib: &Library,
        group: usize,
        phase: f64,
        exact: bool,
        out: &mut [f64; 21],
    ) {
        if exact {
            let g = lib.gait(self.gait);
            for &s in GROUP_SLOTS[group] {
                out[s] = g.adjusted(s, phase, self.froude);
            }
            return;
        }
        let gs = &self.groups[group];
        let mut acc = gs.offset;
        each_harmonic(phase, gs.sin.len(), |h, a, b| {
            let (rs, rc) = (&gs.sin[h], &gs.cos[h]);
            for j in 0..WIDTH {
                acc[j] += rs[j] * a + rc[j] * b;
            }
        });
        for (j, &s) in gs.slots.iter().enumerate() {
            out[s] = acc[j];
        }
        for &s in &gs.exact {
            out[s] = lib.gait(self.gait).adjusted(s, phase, self.froude);
        }
    }
}

/// Transitional curves of every slot between two (gait, Froude) states.
#[derive(Debug)]
pub struct TransitionCurves {
    pub curves: Vec<Piecewise>,
}

impl TransitionCurves {
    pub fn eval_group(&self, group: usize, u: f64, out: &mut [f64; 21]) {
        for &s in GROUP_SLOTS[group] {
            out[s] = self.curves[s].eval(u);
        }
    }
}

/// Compiled curves shared by runtimes on one library (a herd reuses them). Bounded: a slider
/// that sweeps through many Froude numbers does not grow it without end.
#[derive(Default, Debug)]
pub struct CurveCache {
    gaits: HashMap<(usize, u64), Arc<GaitCurves>>,
    transitions: HashMap<(usize, u64, usize, u64, usize), Arc<TransitionCurves>>,
}

const CACHE_LIMIT: usize = 512;

pub type SharedCache = Arc<Mutex<CurveCache>>;

pub fn new_cache() -> SharedCache {
    Arc::new(Mutex::new(CurveCache::default()))
}

pub fn gait_curves(
    cache: &SharedCache,
    lib: &Library,
    gait: usize,
    froude: f64,
) -> Arc<GaitCurves> {
    let key = (gait, froude.to_bits());
    let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(v) = c.gaits.get(&key) {
        return v.clone();
    }
    if c.gaits.len() >= CACHE_LIMIT {
        c.gaits.clear();
    }
    let v = Arc::new(GaitCurves::new(lib, gait, froude));
    c.gaits.insert(key, v.clone());
    v
}

pub fn transition(
    cache: &SharedCache,
    lib: &Library,
    a: (usize, f64),
    b: (usize, f64),
    samples: usize,
) -> Arc<TransitionCurves> {
    let key = (a.0, a.1.to_bits(), b.0, b.1.to_bits(), samples);
    let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(v) = c.transitions.get(&key) {
        return v.clone();
    }
    if c.transitions.len() >= CACHE_LIMIT {
        c.transitions.clear();
    }
    let v = Arc::new(TransitionCurves {
        curves: transition_curves(lib.gait(a.0), a.1, lib.gait(b.0), b.1, samples),
    });
    c.transitions.insert(key, v.clone());
    v
}

/// The group (schedule) of a slot: its limb's, FL's for the neck.
pub fn slot_group(slot: usize) -> usize {
    SLOT_LIMB[slot] % 4
}
