"""The protocol room: what is asked of a method and how it is run (docs/architecture.md §7).

Candidate sets (:mod:`.sampling`), the sequential replay (:mod:`.sequential`), the engine that
prepares each method, predicts every query and feeds the scores (:mod:`.engine`; sharded through
Lightning by :mod:`.distributed`), and the paper's top-X,Y cut: cells (:mod:`.cells`), box
coverage / IoU (:mod:`.boxes`), ranking and accuracy (:mod:`.topx`).
"""
