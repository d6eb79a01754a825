//! Undo and redo of scene edits (Ctrl+Z, Ctrl+Shift+Z).
//!
//! A step is the scene as it was before an edit settled: a slider dragged or the stone turned
//! with the mouse is one step when the pointer is let go, and a run of wheel or key edits is
//! one step once [`SETTLE_S`] has passed without another. Display-only settings (view mode,
//! exposure, probe) are not scene edits and are not undone. The stacks hold whole
//! descriptions; a description carrying a large mesh is held at most [`MAX_BYTES`] deep.

use crate::scene::SceneDesc;

/// Seconds without an edit after which the edits so far become one step.
pub const SETTLE_S: f64 = 0.4;
/// Steps kept at most.
pub const MAX_STEPS: usize = 200;
/// The most memory the steps hold (bytes, estimated from their meshes).
pub const MAX_BYTES: usize = 512 << 20;

#[derive(Clone, Debug)]
pub struct History {
    undo: Vec<SceneDesc>,
    redo: Vec<SceneDesc>,
    /// The scene as of the last step (what an undo of the edits since returns to).
    committed: SceneDesc,
    /// UI time of the last edit not yet a step.
    pending_since: Option<f64>,
}

impl History {
    pub fn new(desc: &SceneDesc) -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            committed: desc.clone(),
            pending_since: None,
        }
    }

    /// An edit was made at `now` (UI seconds).
    pub fn touched(&mut self, now: f64) {
        self.pending_since = Some(now);
    }

    /// Makes the edits so far a step once they have settled and the pointer is up.
    pub fn settle(&mut self, desc: &SceneDesc, now: f64, pointer_down: bool) {
        let Some(since) = self.pending_since else {
            return;
        };
        if pointer_down || now - since < SETTLE_S {
            return;
        }
        self.pending_since = None;
        self.commit(desc);
    }

    /// Makes `desc` a step at once if it differs from the last one.
    fn commit(&mut self, desc: &SceneDesc) {
        if *desc == self.committed {
            return;
        }
        let before = std::mem::replace(&mut self.committed, desc.clone());
        self.undo.push(before);
        self.redo.clear();
        self.trim();
    }

    /// Back one step: `desc` becomes the scene before the last step (or before the edits not
    /// yet a step). False if there is nothing to undo.
    pub fn undo(&mut self, desc: &mut SceneDesc) -> bool {
        self.step(desc, true)
    }

    /// Forward one step undone. False if there is nothing to redo (an edit since an undo
    /// clears what could be redone).
    pub fn redo(&mut self, desc: &mut SceneDesc) -> bool {
        self.step(desc, false)
    }

    /// One step back (from the undo stack to the redo stack) or forward.
    fn step(&mut self, desc: &mut SceneDesc, back: bool) -> bool {
        self.pending_since = None;
        self.commit(desc);
        let (from, to) = if back {
            (&mut self.undo, &mut self.redo)
        } else {
            (&mut self.redo, &mut self.undo)
        };
        let Some(scene) = from.pop() else {
            return false;
        };
        to.push(std::mem::replace(&mut self.committed, scene));
        *desc = self.committed.clone();
        true
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty() || self.pending_since.is_some()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    fn trim(&mut self) {
        let mut bytes: usize = self.undo.iter().map(approx_bytes).sum();
        while self.undo.len() > MAX_STEPS || (bytes > MAX_BYTES && self.undo.len() > 1) {
            bytes -= approx_bytes(&self.undo.remove(0));
        }
    }
}

/// What a description holds beyond its few hundred bytes: its meshes' vertices and triangles.
fn approx_bytes(d: &SceneDesc) -> usize {
    use crate::geometry::cuts::Cut;
    d.gems
        .iter()
        .map(|g| match &g.cut {
            Cut::Mesh(m) => 24 * (m.vertices.len() + m.triangles.len()),
            _ => 0,
        })
        .sum::<usize>()
        + 1024
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_n(n: f64) -> SceneDesc {
        let mut d = crate::scene::default_desc();
        d.gems[0].material.n_o = n;
        d
    }

    #[test]
    fn a_drag_is_one_step_and_redo_follows_undo() {
        let mut d = with_n(1.5);
        let mut h = History::new(&d);
        for (k, n) in [1.6, 1.7, 1.8].into_iter().enumerate() {
            d = with_n(n);
            h.touched(k as f64 * 0.1);
            h.settle(&d, k as f64 * 0.1 + 1.0, true);
        }
        h.settle(&d, 5.0, false);
        assert!(h.undo(&mut d));
        assert_eq!(d, with_n(1.5));
        assert!(!h.undo(&mut d));
        assert!(h.redo(&mut d));
        assert_eq!(d, with_n(1.8));
        assert!(!h.can_redo());
    }

    #[test]
    fn an_unsettled_edit_is_undone_and_an_edit_after_undo_clears_redo() {
        let mut d = with_n(1.5);
        let mut h = History::new(&d);
        d = with_n(1.6);
        h.touched(0.0);
        h.settle(&d, 0.1, false);
        assert!(h.undo(&mut d), "the edit not yet settled is a step");
        assert_eq!(d, with_n(1.5));
        d = with_n(2.0);
        h.touched(1.0);
        h.settle(&d, 2.0, false);
        assert!(!h.can_redo());
        assert!(h.undo(&mut d));
        assert_eq!(d, with_n(1.5));
    }

    #[test]
    fn the_stack_is_bounded() {
        let mut d = with_n(1.0);
        let mut h = History::new(&d);
        for k in 0..MAX_STEPS + 50 {
            d = with_n(1.0 + k as f64 * 1e-3);
            h.touched(k as f64);
            h.settle(&d, k as f64 + 1.0, false);
        }
        assert_eq!(h.undo.len(), MAX_STEPS);
    }
}
