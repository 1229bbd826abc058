# The vSLAM engine's own feature: a bag of visual words per crop (ORB or SIFT words from a train-role vocabulary, tf-idf, L2-normalised), as DBoW2 for ORB-SLAM.
_target_: lcdicd_zoo.features.bow.BowFeature
vocabulary: ${bow_vocab}     # the vocabulary (conf/model/bow_vocab.yaml, bow_vocab.*): its size, words and detector, fitted on the train images and cached
