"""The one home of words: categories and aliases, kinds, senses (WordNet, text similarity),
the parser's lexicon, floors and the spatial relations (one ``RelationDef`` per RelationType).

A base unit, beside ``scene`` and ``geometry`` in the import layering: every stage, the world's
wording and the benchmarks read words from here, none keeps a copy.
"""
