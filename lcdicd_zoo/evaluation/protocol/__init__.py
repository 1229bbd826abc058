"""The protocol room: what is asked of a method and how it is run (docs/architecture.md §7).

Candidate sets (:mod:`.sampling`), the sequential replay (:mod:`.sequential`), the engine that
prepares each method, predicts every query and hands the maps to the metrics room (:mod:`.engine`;
sharded through Lightning by :mod:`.distributed`; the maps held in bounded memory by
:mod:`.locstore`), the swapped second pass of temporal consistency (:mod:`.temporal`), and the
paper's top-X,Y cut: cells (:mod:`.cells`), box coverage / IoU (:mod:`.boxes`), ranking and
accuracy (:mod:`.topx`).
"""
