//! A `Model`'s scratch state: what its single-pose calls reuse, so a call
//! allocates nothing.

use fastcable_core::{Data, FkSolution, IkSolution, Manipulator};

/// One solve's scratch state and outputs.
pub(crate) struct Scratch {
    pub(crate) data: Data,
    pub(crate) ik: IkSolution,
    pub(crate) fk: FkSolution,
}

impl Scratch {
    pub(crate) fn new(model: &Manipulator) -> Self {
        Self {
            data: Data::new(model),
            ik: IkSolution::new(model),
            fk: FkSolution::new(model),
        }
    }
}
