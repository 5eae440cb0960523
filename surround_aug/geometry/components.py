"""Connected components of a small undirected graph, vectorized (lanes joined by neighbour edges)."""

from __future__ import annotations

import numpy as np


def min_label_components(num_nodes: int, edges: np.ndarray) -> np.ndarray:
    """``(N,)`` int64 component of each node of the undirected graph ``edges`` ``(E, 2)`` int (node indices),
    labelled by the smallest node index in it (an isolated node is its own label).

    Min-label propagation with pointer jumping: each round gives both ends of every edge the smaller of their
    labels, then each node its label's label; labels only fall and stop at each component's minimum, in at most
    about the component's diameter of rounds, fewer with the jumps (the same partition as
    ``scipy.sparse.csgraph.connected_components``, without building a sparse matrix or validating it, which
    dominate for a map's few hundred lanes).
    """
    label = np.arange(num_nodes, dtype=np.int64)
    edges = np.asarray(edges, np.int64).reshape(-1, 2)
    if num_nodes == 0 or len(edges) == 0:
        return label
    a, b = edges[:, 0], edges[:, 1]
    while True:
        low = np.minimum(label[a], label[b])
        new = label.copy()
        np.minimum.at(new, a, low)
        np.minimum.at(new, b, low)
        new = new[new]  # pointer jumping: a node takes its label's label
        if np.array_equal(new, label):
            return label
        label = new
