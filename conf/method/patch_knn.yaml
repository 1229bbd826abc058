# PatchCore-style anomaly map: distance of each query patch to its nearest patch in a coreset memory bank of the map's patches.
defaults:
  - /feature@backbone: generic_ae  # method.patch_knn.backbone: any feature/ option with a feature map (feature@method.patch_knn.backbone=torchvision)
  - _self_

_target_: lcdicd_zoo.models.patch_knn.detector.PatchKNNDetector
backbone:
  map_layers: [1]            # generic AE encoder stage 1 (stride 2; picked on data.generator.seed=1); another backbone: add ~method.patch_knn.backbone.map_layers
source: map                  # map: one coreset bank of every map image's patches (PatchCore) | reference: the patches of the retrieval.top references
bank_size: 8192              # coreset size (greedy k-center; picked on data.generator.seed=1 from 1024 / 4096 / 8192)
max_candidates: 50000        # seeded random subset of the map's patches the coreset is chosen from (bounds prepare time)
projection_dim: 128          # random projection the coreset distances are measured in (null: none)
neighbourhood: 3             # each patch = the mean feature of its k x k neighbourhood (PatchCore's local aggregation)
sigma: 4.0                   # Gaussian smoothing of the upsampled distance map, query pixels (PatchCore: 4)
retrieval: ${retrieval}      # source=reference only: the references (retrieval/: lcd, global)
batch_images: 16             # map images through the backbone per batch
seed: ${seed}                # candidate subset, projection and coreset start
progress: ${eval.progress}   # progress bar while building the bank
