# GEMM distances chunked over the map, identical to dense: a bounded-error band is rechecked with cdist.
_target_: lcdicd_zoo.retrieval.index.ExactIndex
chunk_entries: 262144        # part features per GEMM call: bounds the temporaries (n_q x chunk floats)
