# A detection network's boxes, class-agnostic (score threshold, NMS, top-K), plus grid5; by default proposal_net, trained on the train images' object boxes.
#   python -m lcdicd_zoo eval proposal=detector                                  # proposal_net from the cache, or trained now
#   python -m lcdicd_zoo eval proposal=detector proposal.weights=/path/to/proposal_net_state_dict.pt
#   python -m lcdicd_zoo eval proposal=detector proposal.architecture=fasterrcnn_mobilenet_v3_large_fpn proposal.weights=DEFAULT
_target_: lcdicd_zoo.proposals.detector.DetectorProposals   # (image) -> (6 + up to top_k, 4) XYXY boxes, box 0 = full image
model: ${proposal_net}       # proposal_net's config (conf/model/proposal_net.yaml, proposal_net.*): its network's shape and cache entry
architecture: proposal_net   # proposal_net (the package's CenterNet) | a torchvision.models.detection builder (fasterrcnn_mobilenet_v3_large_fpn, fcos_resnet50_fpn, ...)
weights: null                # null: proposal_net trained on the train role (cached; eval trains it when missing) | /path/to/state_dict.pt | DEFAULT (torchvision's, needs internet or the hub cache)
score_threshold: 0.02        # detections scoring below this are dropped (proposal_net: the heat-map peak's sigmoid); 0.02 chosen on data.generator.seed=1 (README, "Proposal recall"): top_k binds there
top_k: 20                    # most detection boxes per image (after NMS), best first
nms_iou: 0.5                 # a box overlapping a better one by more IoU than this is dropped (class-agnostic torchvision NMS)
candidates: 100              # proposal_net: heat-map peaks (3x3 local maxima) decoded per image before the threshold
