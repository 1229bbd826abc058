# PatchCore-style anomaly map: distance of each query patch to its nearest patch in a coreset memory bank of the map's patches.
_target_: lcdicd_zoo.models.patch_knn.detector.PatchKNNDetector
backbone: ${backbone}        # the feature map (feature@backbone=generic_ae | torchvision; generic_ae: backbone.map_layers)
source: map                  # map: one coreset bank of every map image's patches (PatchCore) | reference: the patches of the retrieval.top references
bank_size: 4096              # coreset size (greedy k-center; picked on data.generator.seed=1)
max_candidates: 50000        # seeded random subset of the map's patches the coreset is chosen from (bounds prepare time)
projection_dim: 128          # random projection the coreset distances are measured in (null: none)
neighbourhood: 3             # each patch = the mean feature of its k x k neighbourhood (PatchCore's local aggregation)
sigma: 4.0                   # Gaussian smoothing of the upsampled distance map, query pixels (PatchCore: 4)
retrieval: ${retrieval}      # source=reference only: the references (retrieval/: lcd, global)
batch_images: 16             # map images through the backbone per batch
seed: ${seed}                # candidate subset, projection and coreset start
progress: ${eval.progress}   # progress bar while building the bank
