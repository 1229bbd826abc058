# The reference search: one (n_q, M, n) cdist matrix per query over its database, NBNN and ranks on it.
_target_: lcdicd_zoo.retrieval.index.DenseIndex
distance: exact              # exact (torch.cdist, exact ties) | mm (one matmul, faster, rounding error)
rank_method: count           # count | sort: two exact ways to count strictly closer entries
