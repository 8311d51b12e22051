"""Review of issue 13: the counterexample the README leaves "not yet explained".

README, Not done yet: hypothesis drew 2B at 46.1 Hz, U 40 m/s, Ixx 3, a 4 G command, settling at
(-0.6192, 0.7000) against the LTI's (-0.6221, 0.7082). Reproduced here: in the last 0.5 s of
that run the fin command sits at the law's limit on 74 of 500 ticks, so the loop is saturated
in steady state and the LTI's DC value does not apply. The proof's linear-range filter
(``check_settles_to_lti_dc``: ``assume(max |fin_cmd| < limit_rad * (1 - 1e-9))``) lets it
through because the law's clamp ``FIN_Q.from_float(pi/2)`` is 89.99998 deg, 1.8e-5 deg below
the plant's limit, i.e. below the filter's threshold: the filter never sees a saturated law
at the default limit. The property must reject this example (``assume``), not fail on it.
"""

from __future__ import annotations

from hypothesis import Phase, example, given, settings
from hypothesis import strategies as st

from tests.tools.spin.test_closed_loop import check_settles_to_lti_dc, make_law


@settings(phases=(Phase.explicit,), deadline=None, database=None)
@example(top="2B", hz=46.1, U=40.0, ixx=3.0, cmd=4j)
@given(top=st.just("2B"), hz=st.just(46.1), U=st.just(40.0), ixx=st.just(3.0), cmd=st.just(4j))
def test_a_saturated_steady_state_is_outside_the_dc_proof(top, hz, U, ixx, cmd):
    check_settles_to_lti_dc(make_law, top, hz, U, ixx, cmd)
