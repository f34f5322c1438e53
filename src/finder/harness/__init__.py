"""The outer harness (paper Sec. 3.5): sequential grounding and object QA over one inner loop.

Not built yet: the requests' session fields (``FinderRequest.resolved_objects``,
``step_label``, ``future_steps``, ``mentioned_entities``) exist, and ``finder serve``'s
sessions already fill ``resolved_objects``. This package is where the harness goes.
"""
