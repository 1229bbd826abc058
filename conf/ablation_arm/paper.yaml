# @package _global_
# Ablation arm (+experiment=ablation): the paper's LCD-ICD as configured by default (proposal=grid5,
# feature=generic_ae, fusion=harmonic, pooling=min); every other arm changes one of these four.
