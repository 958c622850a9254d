//! Helpers shared by the integration tests that build frames by hand.

use polars::prelude::*;

/// The frames one under another (all with the same columns); panics on none.
pub fn stack(frames: Vec<DataFrame>) -> DataFrame {
    let mut it = frames.into_iter();
    let mut all = it.next().expect("at least one frame");
    for f in it {
        all.vstack_mut_owned(f).expect("frames with the same columns");
    }
    all
}
