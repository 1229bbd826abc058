"""``feature=bow``'s vocabulary: a k-means of the train role's OpenCV keypoint descriptors, and idf
(the feature and the words' maths: ``features/bow.py``, ``features/bow_vocabulary.py``)."""
