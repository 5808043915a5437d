"""SDT-BP: swift distance-transformed loopy belief propagation (thesis chapter 5).

``kernels`` holds the compiled (numba) message passing and pruning loops, ``solver``
the DT-BP / SDT-BP driver, graphs (4-connected grid, k-NN) and the energy, ``exact``
the min-cut optimum of the convex (linear) energy used as ground truth.
"""

from perception.sdtbp.solver import (
    BPResult,
    EarlyStopping,
    Graph,
    belief_propagation,
    energy,
    graph_from_edges,
    grid_graph,
    knn_graph,
    message,
    warm_up,
)

__all__ = [
    "BPResult",
    "EarlyStopping",
    "Graph",
    "belief_propagation",
    "energy",
    "graph_from_edges",
    "grid_graph",
    "knn_graph",
    "message",
    "warm_up",
]
