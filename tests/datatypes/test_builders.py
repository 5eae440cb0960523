"""tracks_from_positions: headings follow the motion and hold the last moving heading while still."""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes.builders import tracks_from_positions


def test_heading_holds_while_still_and_is_zero_before_the_first_move():
    # agent 0: still for 3 steps, then +y at 1 m/step, then still. agent 1: +x, still, -x.
    p0 = np.array([[0, 0], [0, 0], [0, 0], [0, 0], [0, 1], [0, 2], [0, 3], [0, 3], [0, 3], [0, 3]], float)
    p1 = np.array([[0, 0], [1, 0], [2, 0], [2, 0], [2, 0], [2, 0], [1, 0], [0, 0], [-1, 0], [-2, 0]], float)
    h = tracks_from_positions(np.stack([p0, p1]), 1.0).heading
    # np.gradient (central differences): agent 0 moves from step 3 (v = 0.5 m/s) to step 7 (0.5 m/s)
    np.testing.assert_allclose(
        h[0], [0, 0, 0, np.pi / 2, np.pi / 2, np.pi / 2, np.pi / 2, np.pi / 2, np.pi / 2, np.pi / 2]
    )
    np.testing.assert_allclose(h[1], [0, 0, 0, 0, 0, np.pi, np.pi, np.pi, np.pi, np.pi])
