# @package bow_vocab
# The visual vocabulary of feature=bow: ORB (or SIFT) descriptors of the benchmark's train images, clustered by seeded k-means (k-majority for ORB's bits), with tf-idf weights.
#   python -m lcdicd_zoo train model=bow_vocab [bow_vocab.words=512 bow_vocab.detector.kind=sift]
_target_: lcdicd_zoo.models.bow.trainable.BowVocabTrainable
name: bow_vocab                # this file's name: the model cache folder and `train model=bow_vocab`
size: [128, 128]               # (h, w) crops (and, for the fit, whole train images) are resized to before detection
words: 256                     # vocabulary size k = the feature's length (DBoW2's ORB vocabulary: 10^6 words in a tree; one flat level here)
max_descriptors: 50000         # at most this many train descriptors (a seeded subset) are clustered; all count for the idf
max_iter: 50                   # Lloyd iterations at most (it stops earlier when no assignment changes)
detector:                      # OpenCV core keypoints + descriptors, per crop
  kind: orb                    # orb (binary, Hamming words; ORB-SLAM's) | sift (128 floats, L2 words)
  n_features: 200              # at most this many keypoints per crop (the strongest)
  fast_threshold: 10           # ORB: FAST corner threshold (OpenCV's default 20; lower finds more on smooth crops)
  edge_threshold: 15           # ORB: border left free of keypoints in px (>= patch_size; OpenCV's 31 leaves little of a 128 px crop)
  patch_size: 15               # ORB: side of the patch each descriptor is computed on (OpenCV's 31)
  n_levels: 4                  # ORB: scale-pyramid levels (OpenCV's 8)
  scale_factor: 1.2            # ORB: pyramid scale step
  contrast_threshold: 0.04     # SIFT: contrast threshold (OpenCV's default)
checkpoint: null               # a folder exported by `train model=bow_vocab` (holds manifest.json) to use as is, instead of the cache
