"""The knowledge base: object catalog, lexicon, corpus → facts (spaCy) → verb–object graph → P(o|a).

Imports nothing else of mimic. Heavy dependencies (spaCy) load lazily, inside the parser.
"""
