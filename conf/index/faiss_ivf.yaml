# faiss IndexIVFFlat: inverted lists over a k-means coarse quantizer, approximate kNN (needs faiss-cpu).
_target_: lcdicd_zoo.retrieval.index.FaissIndex
kind: ivf                    # IndexIVFFlat
depth: 100                   # neighbours listed per query part: NBNN candidates and ICD ranks (<= depth + 1)
nlist: 256                   # inverted lists (trained on the map's entries; needs >= nlist entries)
nprobe: 16                   # lists visited per query part: recall against speed
threads: 0                   # faiss OpenMP threads (0: torch's thread count)
