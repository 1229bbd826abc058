# faiss IndexHNSWFlat: a navigable small-world graph, approximate kNN without training (needs faiss-cpu).
_target_: lcdicd_zoo.retrieval.index.FaissIndex
kind: hnsw                   # IndexHNSWFlat
depth: 100                   # neighbours listed per query part: NBNN candidates and ICD ranks (<= depth + 1)
hnsw_m: 32                   # graph degree
ef_construction: 80          # candidate list while building
ef_search: 128               # candidate list while searching (raised to depth when smaller)
threads: 0                   # faiss OpenMP threads (0: torch's thread count)
