# FC-Siam-diff (Daudt et al. 2018): a siamese U-Net trained from scratch on the train pairs' change masks, its skip features fused by their absolute difference; LoC = its change probability of the query against each reference, pooled.
_target_: lcdicd_zoo.models.siamese.detector.SiameseDetector
model: ${fc_siam_diff}          # the network and its training (conf/model/fc_siam_diff.yaml, fc_siam_diff.*)
retrieval: ${retrieval}       # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}           # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
registration: null            # none: the network sees the reference as it is (trained with a random homography on it); ${registration} registers it first
uncovered_loc: 0.0            # LoC of query pixels a registered reference does not cover (with a registration only)
