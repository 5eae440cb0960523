"""``min_label_components`` against scipy's connected components, and hand-computed cases."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from surround_aug.geometry.components import min_label_components


def scipy_min_labels(num_nodes: int, edges: np.ndarray) -> np.ndarray:
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(num_nodes, num_nodes))
    _, component = connected_components(graph, directed=False)
    _, first = np.unique(component, return_index=True)
    return first[component]


def test_hand_computed():
    # 0-3, 3-5 and 1-4: {0, 3, 5} -> 0, {1, 4} -> 1, 2 alone, 6 alone
    edges = np.array([[3, 5], [0, 3], [4, 1]])
    np.testing.assert_array_equal(min_label_components(7, edges), [0, 1, 2, 0, 1, 0, 6])
    np.testing.assert_array_equal(min_label_components(3, np.zeros((0, 2), int)), [0, 1, 2])
    assert min_label_components(0, np.zeros((0, 2), int)).shape == (0,)


def test_a_long_chain_in_reverse_order():
    n = 257  # the worst case for plain propagation: the minimum starts at one end
    edges = np.stack([np.arange(n - 1, 0, -1), np.arange(n - 2, -1, -1)], 1)
    np.testing.assert_array_equal(min_label_components(n, edges), np.zeros(n))


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 40), st.data())
def test_equals_scipy(num_nodes, data):
    pairs = data.draw(st.lists(st.tuples(st.integers(0, num_nodes - 1), st.integers(0, num_nodes - 1)), max_size=60))
    edges = np.asarray(pairs, np.int64).reshape(-1, 2)
    got = min_label_components(num_nodes, edges)
    assert got.dtype == np.int64
    np.testing.assert_array_equal(got, scipy_min_labels(num_nodes, edges))
