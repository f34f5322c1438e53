"""The outer harness (paper Sec. 3.5, Appendix A): sequential grounding and object QA over one
inner loop, by writing task and session context into ``FinderRequest`` (never changing the loop).

- :mod:`finder.harness.session`: ``Session``, the persisted memory (resolved objects, mentioned
  entities, regions, the held object);
- :mod:`finder.harness.context`: instruction -> grounding query + context (``resolve_step``), and
  the hooks the rule planner (``apply_request_context``) and the router (``time_filter``) call;
- :mod:`finder.harness.sequential`: ``run_chain`` over a task chain;
- :mod:`finder.harness.qa` / :mod:`finder.harness.answers`: questions -> requests -> typed answers;
- :mod:`finder.harness.clock`: clock times; :mod:`finder.harness.cli`: ``finder session ...``
  (``finder demo --tasks`` is :mod:`finder.task_demo`: it generates ground truth with the world).
"""
