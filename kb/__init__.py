"""The knowledge base: object catalog, lexicon, corpus → facts (spaCy) → verb–object graph → P(o|a).

Imports nothing else of mimic. Heavy dependencies (spaCy) load lazily, inside the parser.

Modules, in the order data flows:
    catalog.py   domains/objects.yaml → Catalog (classes, aliases, categories, specs)
    lexicon.py   domains/lexicon.yaml → Lexicon (verbs and phrasal verbs → primitives)
    corpus.py    corpus files → lines with file:line; atomic append
    nlp.py       the spaCy pipeline, loaded once (without ner, without torch)
    extract.py   a parsed sentence → Facts (pure over the dependency tree)
    parse.py     sentences → SentenceFacts, re-parsing misread imperatives only
    counts.py    facts → the counts queries read
    graph.py     facts + catalog → networkx graph; node-link JSON and GraphML export
    rank.py      P(o | a) and P(target | a, object) with smoothing and category back-off
    cache.py     content-hashed cache (per corpus file, and the whole build)
    build.py     the one place that reads the domain files: sources → Built
    api.py       KnowledgeBase, the facade the planner and the CLI use
    evaluate.py  fact accuracy on a held-out set
    plot.py      the P(o|a) heatmap and the graph picture
    messages.py  every error code and text
"""
