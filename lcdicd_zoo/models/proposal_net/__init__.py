"""``proposal_net``: a class-agnostic object detector trained on the train images' object boxes (else
the train pairs' change boxes), the default network of ``proposal=detector`` (docs/architecture.md
§6.1)."""
