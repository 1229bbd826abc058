"""Bag of visual words (``feature=bow``): OpenCV keypoints, a k-means vocabulary of the train role, tf-idf."""
