# A siamese ResNet-18 encoder-decoder trained on the train pairs; LoC = its change probability of the query against each reference, pooled.
_target_: lcdicd_zoo.models.siamese.detector.SiameseDetector
model: ${siam_resnet}          # the network and its training (conf/model/siam_resnet.yaml, siam_resnet.*)
retrieval: ${retrieval}       # the references in the simultaneous setting (retrieval/: lcd, global); the GT reference alone in gt_viewpoint
pooling: ${pooling}           # pixel-wise pooling over the maps of the retrieval.top references compared (pooling/: min, mean, score_weighted, top1)
registration: null            # none: the network sees the reference as it is (trained with a random homography on it); ${registration} registers it first
uncovered_loc: 0.0            # LoC of query pixels a registered reference does not cover (with a registration only)
