//! Resets of parts of the state (maths only): a part set outright, its correlations with the
//! rest dropped. When to reset, and to what, is the policy's ([`fusion`](crate::filter::fusion)).

use super::state::{self, E, NO, PSI, State, V};
use crate::angle::wrap_rad_pi;

/// Sets the heading outright (start from a course or a compass): no correlation with the rest.
pub(crate) fn set_heading(st: &mut State, psi: f64, var: f64) {
    for i in 0..state::N {
        st.p[(PSI, i)] = 0.0;
        st.p[(i, PSI)] = 0.0;
    }
    st.x[PSI] = wrap_rad_pi(psi);
    st.p[(PSI, PSI)] = var;
}

/// Reverses the sign of the speed state (reverse gear detected from course).
pub(crate) fn flip_speed(st: &mut State) {
    st.x[V] = -st.x[V];
    for i in 0..state::N {
        if i != V {
            st.p[(V, i)] = -st.p[(V, i)];
            st.p[(i, V)] = -st.p[(i, V)];
        }
    }
}

/// Sets the speed outright to `v` with variance `var`: no correlation with the rest.
pub(crate) fn reset_speed(st: &mut State, v: f64, var: f64) {
    for i in 0..state::N {
        st.p[(V, i)] = 0.0;
        st.p[(i, V)] = 0.0;
    }
    st.x[V] = v;
    st.p[(V, V)] = var;
}

/// Moves the position to `(e, n)` with variance `var` per axis, dropping its correlations.
pub(crate) fn reset_position(st: &mut State, e: f64, n: f64, var: f64) {
    for r in [E, NO] {
        for i in 0..state::N {
            st.p[(r, i)] = 0.0;
            st.p[(i, r)] = 0.0;
        }
        st.p[(r, r)] = var;
    }
    st.x[E] = e;
    st.x[NO] = n;
}
