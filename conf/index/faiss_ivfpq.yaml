# faiss IndexIVFPQ: inverted lists with product-quantised codes, compact and approximate (needs faiss-cpu).
_target_: lcdicd_zoo.retrieval.index.FaissIndex
kind: ivfpq                  # IndexIVFPQ
depth: 100                   # neighbours listed per query part: NBNN candidates and ICD ranks (<= depth + 1)
nlist: 256                   # inverted lists (trained on the map's entries; needs >= nlist entries)
nprobe: 16                   # lists visited per query part
pq_m: 32                     # sub-quantizers (must divide D)
pq_bits: 8                   # bits per sub-quantizer code
threads: 0                   # faiss OpenMP threads (0: torch's thread count)
