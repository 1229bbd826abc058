# A torchvision backbone cut at one layer, with LOCAL weights (nothing downloads unless weights names torchvision's own).
#   python -m lcdicd_zoo eval feature@method.feature_diff.backbone=torchvision method.feature_diff.backbone.weights=/path/to/resnet18.pth methods=[feature_diff]
_target_: lcdicd_zoo.features.torchvision_backbone.TorchvisionBackbone
arch: resnet18               # any torchvision.models.get_model name with named child layers (resnet18/50, mobilenet_v3_small/large, efficientnet_b0, vgg16, ...)
weights: ???                 # /path/to/state_dict.pth (torch.save(model.state_dict())) | random (seeded init, a control) | DEFAULT (torchvision's download, needs internet or the hub cache)
layer: layer2                # the last child module kept; its output is the feature map (ResNet layer2: stride 8); last = the last one before the pooling / classifier (ResNet layer4, VGG / MobileNet / EfficientNet features)
size: [224, 224]             # (h, w) crops are resized to for the vector feature (LCD-ICD, retrieval)
normalize: true              # L2-normalise the pooled vector feature
pool: gem                    # vector feature's pooling over locations: gem (generalised mean, image retrieval's standard) | avg (global average, the classifier's own)
p: 3.0                       # GeM exponent (fixed, > 0; 1 = mean of the map clamped at 1e-6, large = max; 3 as Radenović et al.)
seed: ${seed}                # seed of the random initialisation (weights=random; also the init before loading a file)
