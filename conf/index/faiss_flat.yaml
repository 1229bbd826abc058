# faiss IndexFlatL2: brute-force kNN per part, ranks exact up to the kNN depth (needs faiss-cpu).
_target_: lcdicd_zoo.retrieval.index.FaissIndex
kind: flat                   # IndexFlatL2
depth: 100                   # neighbours listed per query part: NBNN candidates and ICD ranks (<= depth + 1)
threads: 0                   # faiss OpenMP threads (0: torch's thread count)
