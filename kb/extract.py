"""A parsed sentence (spaCy Doc) → facts, with catalog names and lexicon verbs.

Pure over the dependency tree: it reads tokens (`lower_`, `lemma_`, `pos_`, `dep_`, `head`,
`children`) and never loads spaCy itself, so it can be tested with any parse. The rules, in order:

- a verb is a token whose lemma (or text) opens a lexicon entry, used as a verb (VERB, the root,
  or a conjunct); a particle child makes it phrasal ("pick ... up"); a negated verb says nothing;
- its object is the direct object (or the passive subject, or the noun an `acl` verb modifies),
  with conjuncts ("the apples and the pears"); a verb without one shares its conjunct's object
  ("pick up and place the banana");
- a noun phrase becomes a catalog name by folding modifiers into the longest class name ("small
  plastic box" → plastic-box, attribute small), through parts ("cap of the black bottle"),
  quantities ("a bunch of grapes") and pronouns (the last object of the sentence; a target's pronoun
  skips its own fact's objects: "put the banana in it" has no target);
- the target is only ever a destination: the first destination phrase (place, push, tilt, move;
  the dative of give/hand); where the object comes from ("out of the box") is its source, so a
  pick's target is null; pour-like verbs take the vessel from the source phrase when their object
  is the content ("pour the water from the blue bottle"); a path ("across the table") is the target
  only when no end point follows ("... to the person");
- idle and move name no object ("wait a moment", "go to the bowl"); a verb of `without_object`
  with none ("move over to the bowl", "move your arm above the cup") is a move; a thing that goes
  ("the roll goes into the basket") is no move of the hand;
- one act is one fact: a purpose or means clause of the same primitive ("tip the bottle to pour
  into the bowl", "open it by turning its cap") lends its roles to the main verb; of another
  primitive it is a second act on the verb's object ("pick up the bottle to pour into the cup");
  a conjoined verb that only retells its head ("grasp the pear and lift it") adds nothing, unless
  a word makes it a second act ("then close it again");
- misreadings of the small model repaired from the tree: a double object however labelled ("hand
  me the croissant", "hand somebody the grapes": the first noun a person → the target); a noun
  read beside the object ("soda" + modal "can", "toy" + "locomotive"); a passive preposition read
  as a particle ("was taken off the plate"); a share ("one of / half of the bananas").

The small English model misreads bare imperatives ("Grab banana" → a proper noun). `extract` says
so (`initial_verb_missed`) and `retry_text` gives the sentence with a subject ("You must grab
banana"), which kb.parse re-parses for those sentences only.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

from kb.catalog import Catalog
from kb.errors import Location
from kb.facts import Fact
from kb.lexicon import OBJECTLESS, Lexicon

Token = Any  # a spaCy Token; typed loosely so that this module never imports spaCy
Kids = list[list[Token]]  # children of each token, by index

VERB_DEPS = {"ROOT", "conj", "xcomp", "advcl", "pcomp", "ccomp", "acl", "relcl", "dep", "parataxis"}
NOT_VERB_DEPS = {"aux", "auxpass", "compound", "amod", "det", "poss", "pobj", "nsubj", "dobj", "attr"}
MODIFIER_DEPS = {"amod", "compound", "nmod"}
# Destinations that turn a with_destination verb ("take") into its other primitive ("take ... to").
SHIFT_PREPOSITIONS = {"to", "into", "onto", "towards", "toward", "on top of", "inside", "over to"}
# Words that make a conjoined verb of the same primitive a second act, not the first one retold.
SEQUENCE_WORDS = frozenset("then again next afterwards later after before twice back".split())
# "go ahead and grab the lemon": a way of saying please, not a move.
FILLER_ADVERBS = {"ahead"}
# Where a purpose clause ("tip the bottle to pour into the bowl") hangs: on the verb, or on its object.
PURPOSE_DEPS = {"advcl", "xcomp", "relcl", "acl", "ccomp"}
# Words that may stand before an imperative verb; the retry parse drops them.
LEAD_WORDS = frozenset(
    "please now then next first carefully gently slowly quickly just also and finally afterwards so simply"
    " kindly later ,".split()
)
NO_VERB = "no verb of the lexicon"
ADVERB_CARRIERS = {"back", "away", "down", "up", "over", "out", "right", "straight", "directly", "carefully"}
# "the cap of / on / from the bottle": a part noun names the object its phrase names.
PART_PREPOSITIONS = {"of", "on", "from", "off"}
# Prepositions of a path, not an end point: "hand the box across the table to the person" ends at
# the person; a path is the target only when no end point is named ("push the cup across the table").
PATH_PREPOSITIONS = {"across", "along", "through", "past", "around"}
# Where the small model hangs the nouns of a double object ("hand me the croissant": me/dative,
# croissant/oprd; "hand somebody the grapes": grapes/npadvmod; "hand me that croissant": ccomp).
NOMINAL_SLOTS = {"dobj", "dative", "oprd", "npadvmod", "ccomp", "appos", "dep", "attr", "obj", "iobj"}
NOMINAL_POS = {"NOUN", "PROPN", "PRON", "ADJ", "NUM"}
# A noun misread beside the direct object ("toy" + "locomotive"/oprd, "soda" + "can"/AUX punct).
GLUE_DEPS = {"ccomp", "dep", "npadvmod", "oprd", "appos", "punct", "advmod"}


@dataclass
class Extraction:
    facts: list[Fact]
    reason: str | None  # why there is no fact
    initial_verb_missed: bool  # a lexicon verb opens the sentence but was not read as one (misparse)


@dataclass
class _Phrase:
    name: str | None
    attributes: tuple[str, ...]
    words: str  # the phrase as written, for messages


class Extractor:
    """Facts from parsed sentences; holds the catalog and lexicon lookups."""

    def __init__(self, catalog: Catalog, lexicon: Lexicon) -> None:
        self.catalog = catalog
        self.lexicon = lexicon
        self.base_verbs = lexicon.base_verbs
        self._bases: dict[tuple[int, int], str | None] = {}
        self._kids: Kids = []  # children of each token of the sentence being read
        self._source: Location | None = None  # where that sentence was written
        self._tokens: list[Token] = []  # the tokens of that sentence
        self.particles: dict[str, set[str]] = {}
        for entry in lexicon.verbs:
            base, _, particle = entry.partition(" ")
            if particle:
                self.particles.setdefault(base, set()).add(particle)

    def _lefts(self, tok: Token) -> list[Token]:
        return [c for c in self._kids[tok.i] if c.i < tok.i]

    # --- the sentence ---------------------------------------------------------------------------

    def extract(self, doc: Iterable[Token], source: Location | None = None) -> Extraction:
        """The facts of one parsed sentence; `source` is where it was written (kept on each fact)."""
        self._source = source
        tokens = list(doc)
        heads, keys = _heads_and_keys(tokens)
        # Children lists built once: spaCy makes a new Token object on every `.children` step.
        self._kids = [[] for _ in tokens]
        for i, head in enumerate(heads):
            if head != i:
                self._kids[head].append(tokens[i])
        facts: list[Fact] = []
        state = _State(tokens=tokens)
        reasons: list[str] = []
        # Most tokens are no verb of the lexicon; the memo answers that from two integers.
        bases = self._bases
        verbs = [
            t
            for t, key in zip(tokens, keys, strict=True)
            if bases.get(key, 0) is not None and self._is_verb(t)
        ]
        self._tokens = tokens
        used = set()
        told: dict[int, list[Fact]] = {}  # verb index -> its facts, for a conjunct that retells them
        for verb in verbs:
            if verb.i in state.consumed:
                continue
            purposes = self._purposes(verb)
            got = self._verb_facts(verb, state, reasons, keep_bare=bool(purposes))
            for purpose in purposes:
                # "tip the bottle to pour into the bowl" is one act: the clause lends its roles.
                state.consumed.add(purpose.i)
                got = _with_purpose(got, self._verb_facts(purpose, state, reasons, keep_bare=True))
            got = [f for f in got if f.primitive in OBJECTLESS or f.object or f.target or f.source]
            if got:
                used.add(verb.i)
            if self._retold(verb, got, told):
                continue  # one act is one fact
            told[verb.i] = got
            facts.extend(got)
        first = self.first_word(tokens)
        missed = first is not None and self._opens_verb(first) and first.i not in used
        reason = None
        if not facts:
            reason = reasons[0] if reasons else NO_VERB
        return Extraction(facts, reason, missed)

    def first_word(self, tokens: list[Token]) -> Token | None:
        for tok in tokens:
            if tok.lower_ in LEAD_WORDS or tok.is_punct:
                continue
            return tok
        return None

    def retry_text(self, tokens: list[Token]) -> str | None:
        """The sentence with a subject before its opening verb ("You grab banana"), or None."""
        first = self.first_word(tokens)
        if first is None or not self._opens_verb(first):
            return None
        rest = "".join(t.text_with_ws for t in tokens[first.i + 1 :])
        # "You must" makes the model read a verb where a bare "You" or "Please" often does not.
        return f"You must {first.lower_}{first.whitespace_}{rest}"

    def _opens_verb(self, tok: Token) -> bool:
        return self._base(tok) is not None

    def _base(self, tok: Token) -> str | None:
        """The lexicon base verb of a token: its lemma, its text, or a de-inflected text
        ("unscrewed" tagged as an adjective has itself as lemma)."""
        key = (tok.lemma, tok.lower)  # hashes: cheaper than decoding the strings for every token
        if key in self._bases:
            return self._bases[key]
        found = None
        low = tok.lower_
        for form in (tok.lemma_.lower(), low, *_deinflect(low)):
            if form in self.base_verbs:
                found = form
                break
        self._bases[key] = found  # memo: a corpus repeats its words; bounded by its vocabulary
        return found

    def _is_verb(self, tok: Token) -> bool:
        if not self._opens_verb(tok):
            return False
        if tok.dep_ in NOT_VERB_DEPS:
            return False
        if tok.pos_ in ("VERB",):
            return True
        # The small model tags imperatives as NOUN/PROPN/ADJ; it still hangs the object below them.
        if tok.dep_ == "ROOT" or (tok.dep_ == "conj" and tok.pos_ not in ("NOUN", "PROPN")):
            return True
        if tok.dep_ == "acomp" and tok.head.lemma_ in ("be", "get"):  # "the cap was unscrewed"
            return True
        return tok.dep_ in VERB_DEPS and any(c.dep_ == "dobj" for c in self._kids[tok.i])

    def _lemma(self, tok: Token) -> str:
        return self._base(tok) or tok.lower_

    def _purposes(self, verb: Token) -> list[Token]:
        """The lexicon verbs of `verb`'s purpose clauses ("... to pour into the bowl"), on the verb
        or on its object (the small model hangs them on either)."""
        heads = [verb, *[c for c in self._kids[verb.i] if c.dep_ in ("dobj", "obj")]]
        found = [
            c
            for h in heads
            for c in self._kids[h.i]
            if c.i > verb.i
            and c.dep_ in PURPOSE_DEPS
            and self._opens_verb(c)
            and any(a.dep_ == "aux" and a.lower_ == "to" for a in self._kids[c.i])
        ]
        # "open the bottle by turning its cap": the means is the same act, told twice
        for by in self._kids[verb.i]:
            if by.dep_ == "prep" and by.lower_ == "by":
                found += [c for c in self._kids[by.i] if c.dep_ == "pcomp" and self._opens_verb(c)]
        return found

    def _retold(self, verb: Token, got: list[Fact], told: dict[int, list[Fact]]) -> bool:
        """Whether a conjoined verb only retells its head's act ("grasped the apple and lifted it",
        "twist and open the bottle"): the same primitive and roles, with no word between them that
        makes it a second act ("unscrew the bottle, then close it again")."""
        head = verb.head
        if verb.dep_ != "conj" or head.i not in told or not got:
            return False
        same = [(f.primitive, f.object, f.target, f.source) for f in told[head.i]]
        if [(f.primitive, f.object, f.target, f.source) for f in got] != same:
            return False
        between = [t.lower_ for t in self._tokens[head.i + 1 : verb.i]]
        again = [c.lower_ for c in self._kids[verb.i] if c.dep_ == "advmod"]
        return not SEQUENCE_WORDS.intersection(between + again)

    def _effector(self, noun: Token) -> bool:
        """Whether a noun is the demonstrator's own hand ("your arm"), not an object to act on."""
        if noun.lower_ not in self.lexicon.effector_nouns:
            return False
        owned = any(c.dep_ == "poss" and c.lower_ in ("your", "my") for c in self._kids[noun.i])
        return owned or self.catalog.resolve_name(noun.lower_) is None

    def _objectless_fact(
        self, verb: Token, primitive: str, entry: str, particle: Token | None, state: _State
    ) -> list[Fact]:
        """idle or move: no object; a move goes where its destination phrase says. Not when a thing
        is what goes ("the roll goes into the basket") or "go ahead" only means please."""
        kids = self._kids[verb.i]
        if any(c.dep_ == "advmod" and c.lower_ in FILLER_ADVERBS for c in kids):
            return []
        for subject in (c for c in kids if c.dep_ in ("nsubj", "nsubjpass")):
            name = self.phrase(subject, state).name
            if not self._effector(subject) and (name is None or "person" not in self.catalog.ancestors(name)):
                return []  # "until the cap comes off": a thing moves, not the hand
        dest, source, _ = self._prepositional(verb, [], particle, state, [])
        if primitive != "move":
            dest, source = None, None
        if dest is not None:
            state.last_target = dest[0]
        prep = dest[1] if dest else source[1] if source else None
        where = self._source
        return [
            Fact(
                primitive,
                entry,
                None,
                dest[0] if dest else None,
                prep,
                source=source and source[0],
                where=where,
            )
        ]

    # --- one verb -------------------------------------------------------------------------------

    def _verb_facts(
        self, verb: Token, state: _State, reasons: list[str], keep_bare: bool = False
    ) -> list[Fact]:
        """The facts of one verb; `keep_bare` keeps a fact with no role (a purpose clause fills it)."""
        base = self._lemma(verb)
        particle = self._particle(verb, base)
        found = self.lexicon.primitive(base, particle.lower_ if particle is not None else None)
        if found is None:
            return []
        primitive, entry = found
        if any(c.dep_ == "neg" for c in self._kids[verb.i]):
            reasons.append(f"negated verb {verb.text!r}")
            return []
        moved = self._passive_preposition(verb, particle)
        if moved is not None:
            # "the carambola was taken off the plate": "off" read as a particle and the plate as the
            # object; the passive subject is the object and "off the plate" its source.
            particle = None
            found = self.lexicon.primitive(base, None)
            if found is None:
                return []
            primitive, entry = found
        if primitive in OBJECTLESS:
            return self._objectless_fact(verb, primitive, entry, particle, state)
        shifts_alone = entry in self.lexicon.without_object
        objects = self._object_tokens(verb, state, skip=moved[1].i if moved else -1)
        if shifts_alone and all(self._effector(t) for t in objects):
            # "move over to the bowl", "move your arm above the cup": the hand travels, no object
            return self._objectless_fact(verb, self.lexicon.without_object[entry], entry, particle, state)
        if particle is None and not objects:
            # "hand over the croissant", "tip over the bottle": the particle was read as a preposition.
            for child in self._kids[verb.i]:
                noun = _pobj(self._kids, child) if child.dep_ == "prep" else None
                if noun is not None and f"{base} {child.lower_}" in self.lexicon.verbs:
                    particle, objects = child, _with_conjuncts(self._kids, noun)
                    primitive, entry = self.lexicon.primitive(base, child.lower_) or found
                    break
                # "twist open the bottle": the particle was read as a verb of its own, with the object.
                if (
                    child.dep_ in ("xcomp", "ccomp", "acomp")
                    and child.i == verb.i + 1
                    and (f"{base} {child.lower_}" in self.lexicon.verbs)
                ):
                    objs = [c for c in self._kids[child.i] if c.dep_ == "dobj"]
                    if objs:
                        particle, objects = child, _with_conjuncts(self._kids, objs[0])
                        primitive, entry = self.lexicon.primitive(base, child.lower_) or found
                        state.consumed.add(child.i)
                        break
        if not objects and not shifts_alone:
            objects = self._shared_objects(verb)  # after the particle: "twist open ... and empty it"
        double = None
        if primitive == "place" or entry in self.lexicon.with_destination:
            double = self._double_object(verb, state)
            if double is not None:
                objects = double[1]
        phrases = [self.phrase(t, state) for t in objects]
        # A pronoun in the target's place never means this fact's own object ("put the banana in
        # it" is no self-loop): it resolves past them, or to nothing.
        state.own = frozenset(p.name for p in phrases if p.name is not None)
        dative = double[0] if double is not None else self._dative(verb, state)
        dest, source, on_verb = self._prepositional(verb, objects, particle, state, [moved] if moved else [])
        state.own = frozenset()
        if primitive in ("place", "push", "tilt") or entry in self.lexicon.with_destination:
            target = dest or dative
        else:
            target = None
        shift = self.lexicon.with_destination.get(entry)
        if (
            shift
            and target is not None
            and (target is dative or (on_verb and target[1] in SHIFT_PREPOSITIONS))
        ):
            primitive = shift
        elif primitive == "pick":
            target = None  # a target is only ever a destination; where a pick comes from is its source
        if (
            primitive in ("tilt", "rotate")
            and source is not None
            and (not phrases or all(p.name is None for p in phrases))
        ):
            if primitive in self.lexicon.source_object or primitive == "rotate":
                phrases = [_Phrase(source[0], (), "")]
                source = None  # the vessel poured from is the object, not where it comes from
        if primitive == "rotate" and dest is not None and all(p.name is None for p in phrases):
            phrases = [_Phrase(dest[0], (), "")]  # "screw the lid onto the black bottle"
        if primitive == "rotate":
            target, source = None, None
        facts = []
        tname = target[0] if target else None
        for p in phrases or [_Phrase(None, (), "")]:
            src = source if source is not None and source[0] != p.name else None
            tprep = target[1] if target else src[1] if src else None
            if p.name is None and tname is None and src is None and not keep_bare:
                if p.words:
                    reasons.append(f"{verb.text!r}: {p.words!r} is not an object of the catalog")
                else:
                    reasons.append(f"{verb.text!r} names no object")
                continue
            facts.append(
                Fact(
                    primitive,
                    entry,
                    p.name,
                    tname,
                    tprep,
                    p.attributes,
                    source=src[0] if src else None,
                    where=self._source,
                )
            )
            if p.name is not None:
                state.last_object = p.name
            if tname is not None and primitive != "pick":
                state.last_target = tname
        return facts

    def _particle(self, verb: Token, base: str) -> Token | None:
        allowed = self.particles.get(base, set())
        for child in self._kids[verb.i]:
            if child.lower_ not in allowed:
                continue
            kids = list(self._kids[child.i])
            if child.dep_ == "prt" and self._is_preposition(child):
                continue  # "was taken off the tray" with the tray below "off": a preposition
            if child.dep_ == "prt" or (child.dep_ in ("advmod", "prep") and not kids):
                return child
            if child.dep_ == "advmod" and all(k.dep_ == "prep" for k in kids):
                return child  # "put the potatoes back in the basket": the phrase hangs on the particle
        return None

    def _is_preposition(self, word: Token) -> bool:
        """A source or destination preposition with its noun below it, whatever its label."""
        low = word.lower_
        known = low in self.lexicon.source_prepositions or low in self.lexicon.destination_prepositions
        return known and _pobj(self._kids, word) is not None

    def _passive_preposition(self, verb: Token, particle: Token | None) -> tuple[str, Token] | None:
        """(preposition, noun) when a passive verb's "particle" is a preposition with its noun read as
        a direct object ("was taken off the plate"), else None."""
        if particle is None or particle.dep_ != "prt":
            return None
        word = particle.lower_
        if word not in self.lexicon.source_prepositions and word not in self.lexicon.destination_prepositions:
            return None
        kids = self._kids[verb.i]
        if not any(c.dep_ == "nsubjpass" for c in kids):
            return None
        after = [c for c in kids if c.dep_ == "dobj" and c.i > particle.i]
        return (word, after[0]) if after else None

    def _double_object(self, verb: Token, state: _State) -> tuple[tuple[str, None], list[Token]] | None:
        """(recipient, objects) of "hand the person the grapes" / "hand me that croissant": two nouns
        after the verb, the first a person, however the model labelled them; else None."""
        modifiers = {t.i for t in state.glued.values()}  # "soda" of "soda can", glued by _object_tokens
        slots = [
            c
            for c in self._kids[verb.i]
            if c.i > verb.i
            and c.i not in modifiers
            and ((c.dep_ in NOMINAL_SLOTS and c.pos_ in NOMINAL_POS) or c.i in state.glued)
        ]
        if len(slots) == 1:
            # "hand someone the red block": the object read as an apposition of the recipient
            kids = self._kids[slots[0].i]
            slots += [c for c in kids if c.dep_ == "appos" and c.pos_ in ("NOUN", "PROPN")][:1]
        if len(slots) < 2:
            return None
        recipient = self.phrase(slots[0], state).name
        if recipient is None or "person" not in (recipient, *self.catalog.ancestors(recipient)):
            return None
        return (recipient, None), _with_conjuncts(self._kids, slots[1])

    def _object_tokens(self, verb: Token, state: _State, skip: int = -1) -> list[Token]:
        direct = [c for c in self._kids[verb.i] if c.dep_ in ("dobj", "nsubjpass", "obj") and c.i != skip]
        if not direct and verb.dep_ == "acomp":
            direct = [c for c in self._kids[verb.head.i] if c.dep_ in ("nsubj", "nsubjpass")]
        glued: list[Token] = []
        for d in sorted(direct, key=lambda t: t.i):
            # "pushed the toy train": two objects side by side are one compound noun.
            if glued and glued[-1].i == d.i - 1 and d.pos_ != "PRON":  # "tin can" with can as AUX
                state.glued[d.i] = glued.pop()
            glued.append(d)
        direct = glued
        for n, d in enumerate(direct):
            # "take the soda can": the head noun hangs beside its object as a clause ("can" as AUX).
            after = [
                c
                for c in self._kids[verb.i]
                if c.i == d.i + 1 and c.dep_ in GLUE_DEPS and not c.is_punct and c.pos_ != "ADP"
            ]
            if after and self._glues(d, after[0]):
                state.glued[after[0].i] = d
                direct[n] = after[0]
        if not direct and verb.dep_ in ("acl",) and verb.head.pos_ in ("NOUN", "PROPN"):
            direct = [verb.head]
        if not direct:
            # "screw it shut", "push it away": the object is the subject of a small clause.
            direct = [
                s
                for c in self._kids[verb.i]
                if c.dep_ in ("ccomp", "xcomp", "oprd")
                for s in self._kids[c.i]
                if s.dep_ == "nsubj" and s.i > verb.i
            ][:1]
        if not direct:
            # "tilt the can over the bowl": the object read as an apposition or adverbial noun.
            direct = [
                c
                for c in self._kids[verb.i]
                if c.i > verb.i
                and c.dep_ in ("appos", "npadvmod", "oprd", "attr")
                and c.pos_ in ("NOUN", "PROPN")
            ][:1]
        return [t for d in direct for t in _with_conjuncts(self._kids, d)]

    def _shared_objects(self, verb: Token) -> list[Token]:
        """ "pick up and place the banana": a verb without an object shares its conjunct's."""
        for other in [
            *[c for c in self._kids[verb.i] if c.dep_ == "conj"],
            verb.head if verb.dep_ == "conj" else None,
        ]:
            if other is not None and other.i != verb.i and self._opens_verb(other):
                direct = [c for c in self._kids[other.i] if c.dep_ in ("dobj", "nsubjpass")]
                if direct:
                    return [t for d in direct for t in _with_conjuncts(self._kids, d)]
        return []

    def _glues(self, noun: Token, after: Token) -> bool:
        """Whether `after` is the head of `noun`'s phrase: alone `noun` names nothing, or only a
        category where both name a class ("toy" + "locomotive" = toy-train)."""
        if noun.pos_ == "PRON" or noun.lower_ in self.lexicon.pronouns:
            return False  # "twist it open"
        alone = self._fold(noun, self._modifiers(noun)).name
        both = self._fold(after, [*self._modifiers(noun), noun]).name
        if alone is None:
            # the model's usual misreadings glue anyway (for the message); the others only to a name
            return after.dep_ in ("ccomp", "dep", "npadvmod") or both is not None
        return self.catalog.is_category(alone) and both is not None and not self.catalog.is_category(both)

    def _prepositional(
        self,
        verb: Token,
        objects: list[Token],
        particle: Token | None,
        state: _State,
        extra: list[tuple[str, Token]],
    ) -> tuple[tuple[str, str | None] | None, tuple[str, str] | None, bool]:
        """The first destination and the first source that name catalog objects; whether the
        destination hangs on the verb (not on the object, where it may only say where it lies).
        A path ("across the table") is the destination only when no end point is named."""
        dest: tuple[str, str | None] | None = None
        source: tuple[str, str] | None = None
        on_verb = False
        path: tuple[tuple[str, str | None], bool] | None = None
        for head in [verb, *objects]:
            written = self._prep_phrases(head, particle if head.i == verb.i else None)
            for prep, noun in [*extra, *written] if head.i == verb.i else written:
                name = self.phrase(noun, state).name
                if name is None:
                    continue
                if prep in self.lexicon.source_prepositions:
                    source = source or (name, prep)
                elif prep in self.lexicon.destination_prepositions and dest is None:
                    if prep in PATH_PREPOSITIONS:
                        path = path or ((name, prep), head.i == verb.i)
                    else:
                        dest, on_verb = (name, prep), head.i == verb.i
        if dest is None and path is not None:
            dest, on_verb = path
        if dest is None and state.last_target is not None and state.last_target not in state.own:
            # "... then put the apple in there too": there is the last destination of the sentence.
            for child in self._kids[verb.i]:
                if child.dep_ == "advmod" and child.lower_ == "there":
                    preps = [c.lower_ for c in self._kids[child.i] if c.dep_ in ("advmod", "prep")]
                    dest, on_verb = (state.last_target, preps[0] if preps else "there"), True
        return dest, source, on_verb

    def _prep_phrases(self, head: Token, particle: Token | None) -> Iterator[tuple[str, Token]]:
        for child in self._kids[head.i]:
            if particle is not None and child.i == particle.i:
                continue
            if child.dep_ in ("prep", "dative") and child.pos_ == "ADP":
                before = self._tokens[child.i - 1] if child.i else None
                if (
                    child.lower_ == "to"
                    and before is not None
                    and before.lower_ == "over"
                    and before.head.i == head.i
                    and before.dep_ in ("prt", "advmod")
                    and (particle is None or before.i != particle.i)
                ):
                    # "move over to the bowl": "over" read as a particle of a verb that has none
                    for _, noun in _phrase_of(self._kids, child):
                        yield "over to", noun
                    continue
                yield from _phrase_of(self._kids, child)
            elif child.dep_ == "advmod" and child.lower_ in ("next", "close", "onto", "inside"):
                for sub in self._kids[child.i]:
                    if sub.dep_ == "prep":
                        for prep, noun in _phrase_of(self._kids, sub):
                            yield f"{child.lower_} {prep}", noun
            elif child.dep_ == "advmod" and child.lower_ in ADVERB_CARRIERS:
                # "screw the lid back onto the bottle": the phrase hangs on the adverb.
                for sub in self._kids[child.i]:
                    if sub.dep_ == "prep":
                        yield from _phrase_of(self._kids, sub)
            elif child.dep_ == "prt" and _pobj(self._kids, child) is not None:
                yield from _phrase_of(self._kids, child)  # "was lifted off the tray": a preposition
            elif child.dep_ == "prt" and child.lower_ in ("out", "off") and particle is not None:
                # "take the apple out of the bowl" with "take out" a phrasal verb
                for sub in self._kids[child.i]:
                    if sub.dep_ == "prep" and sub.lower_ == "of":
                        for _, noun in _phrase_of(self._kids, sub):
                            yield f"{child.lower_} of", noun
        if particle is not None:
            # "pick up the cup off the table": the particle may carry the phrase ("out of the bowl").
            for sub in self._kids[particle.i]:
                if sub.dep_ == "prep":
                    for prep, noun in _phrase_of(self._kids, sub):
                        joined = particle.lower_ in ("out", "off") and prep == "of"
                        yield (f"{particle.lower_} {prep}" if joined else prep), noun

    def _dative(self, verb: Token, state: _State) -> tuple[str, str | None] | None:
        for child in self._kids[verb.i]:
            if child.dep_ == "dative" and child.pos_ != "ADP":
                name = self.phrase(child, state).name
                if name is not None:
                    return name, None
        return None

    # --- noun phrases ---------------------------------------------------------------------------

    def phrase(self, noun: Token, state: _State) -> _Phrase:
        """The catalog name of the noun phrase headed by `noun`, and its leftover adjectives."""
        low = noun.lower_
        if low in self.lexicon.pronouns and noun.pos_ in ("PRON", "DET", "NUM", "NOUN"):
            # "one of the bananas", "that of the box": the pronoun only picks from its phrase.
            for child in self._kids[noun.i]:
                inner = _pobj(self._kids, child) if child.dep_ == "prep" and child.lower_ == "of" else None
                if inner is not None:
                    return self.phrase(inner, state)
            last = state.last_object if state.last_object not in state.own else None
            return _Phrase(last or self._last_mention(state, noun), (), low)
        is_part = low in self.lexicon.part_nouns or noun.lemma_.lower() in self.lexicon.part_nouns
        for child in self._kids[noun.i]:
            if child.dep_ == "prep" and (
                child.lower_ == "of" or (is_part and child.lower_ in PART_PREPOSITIONS)
            ):
                inner = _pobj(self._kids, child)
                if inner is not None:
                    whole = self.catalog.resolve_name(f"{low} of {inner.lower_}")
                    if whole is not None and child.lower_ == "of":
                        return _Phrase(whole, (), f"{low} of {inner.lower_}")
                    if is_part or low in self.lexicon.quantity_nouns:
                        return self.phrase(inner, state)
        if is_part:
            for child in self._kids[noun.i]:
                if child.dep_ == "poss":
                    return self.phrase(child, state)
            mods = self._modifiers(noun, state)
            if mods:
                found = self._fold(mods[-1], mods[:-1])
                if found.name is not None:
                    return found
        mods = self._modifiers(noun, state)
        found = self._fold(noun, mods)
        return found

    def _last_mention(self, state: _State, before: Token) -> str | None:
        """The nearest catalog noun before a pronoun (not an object of the fact being read), when no
        fact has named an object yet."""
        for tok in reversed(state.tokens[: before.i]):
            if tok.pos_ in ("NOUN", "PROPN"):
                name = self._fold(tok, self._modifiers(tok)).name
                if name is not None and name not in state.own:
                    return name
        return None

    def _modifiers(self, noun: Token, state: _State | None = None) -> list[Token]:
        out: list[Token] = []
        if state is not None and noun.i in state.glued:
            first = state.glued[noun.i]
            out.extend(self._modifiers(first))
            out.append(first)
        for child in self._lefts(noun):
            if child.dep_ in MODIFIER_DEPS:
                out.extend(m for m in self._lefts(child) if m.dep_ == "compound")
                out.append(child)
        return out

    def _fold(self, head: Token, mods: list[Token]) -> _Phrase:
        """Longest run of modifiers + head that is a catalog name; the other modifiers are attributes."""
        words = [m.lower_ for m in mods]
        heads = [head.lower_]
        if head.lemma_.lower() != head.lower_:
            heads.append(head.lemma_.lower())
        written = " ".join([*words, head.lower_])
        for start in range(len(words) + 1):
            for h in heads:
                name = self.catalog.resolve_name(" ".join([*words[start:], h]))
                if name is None:
                    continue
                if start and not self.catalog.resolve(" ".join([*words[start:], h])):
                    # Only a category ("blue plastic bottle" → bottle): one modifier may still name a
                    # class with the head if the words between are skipped ("blue bottle").
                    for k in range(start - 1, -1, -1):
                        cls = self.catalog.resolve(f"{words[k]} {h}")
                        if cls is not None:
                            return _Phrase(cls.name, self._attributes(words, mods, skip=k), written)
                return _Phrase(name, self._attributes(words[:start], mods[:start]), written)
        return _Phrase(None, (), written)

    @staticmethod
    def _attributes(words: list[str], mods: list[Token], skip: int = -1) -> tuple[str, ...]:
        return tuple(
            w
            for i, (w, m) in enumerate(zip(words, mods, strict=True))
            if i != skip and (m.dep_ == "amod" or m.pos_ in ("ADJ", "NOUN", "PROPN"))
        )


@dataclass
class _State:
    """What a sentence has named so far, for pronouns."""

    tokens: list[Token]
    last_object: str | None = None
    glued: dict[int, Token] = field(default_factory=dict)  # noun index -> the noun glued before it
    consumed: set[int] = field(default_factory=set)  # verb tokens read as another verb's particle
    last_target: str | None = None  # for "in there"
    own: frozenset[str] = frozenset()  # objects of the fact being read: never its target's pronoun


def _with_purpose(main: list[Fact], purpose: list[Fact]) -> list[Fact]:
    """A verb's facts with its purpose clause's: one act when both are one primitive ("turn the cap
    to open the bottle"), the clause's roles filling the verb's gaps; else two acts, the clause
    acting on the verb's object when it names none ("pick up the bottle to pour into the cup")."""
    if not purpose:
        return main
    if not main:
        return purpose
    lend = purpose[0]
    if lend.primitive == main[0].primitive:
        return [_fill(m, lend) for m in main]
    held = next((m.object for m in main if m.object is not None), None)
    return [*main, *[replace(p, object=held) if p.object is None else p for p in purpose]]


def _fill(fact: Fact, lend: Fact) -> Fact:
    target = fact.target or lend.target
    source = fact.source or (lend.source if lend.source != (fact.object or lend.object) else None)
    prep = fact.preposition if fact.target or (fact.source and not target) else lend.preposition
    return replace(fact, object=fact.object or lend.object, target=target, source=source, preposition=prep)


def _heads_and_keys(tokens: list[Token]) -> tuple[list[int], list[tuple[int, int]]]:
    """Head index and (lemma, lower) hashes of every token (faster than `doc.to_array` here)."""
    return [t.head.i for t in tokens], [(t.lemma, t.lower) for t in tokens]


def _pobj(kids: Kids, prep: Token) -> Token | None:
    for child in kids[prep.i]:
        if child.dep_ in ("pobj", "obj"):
            return child
    return None


def _phrase_of(kids: Kids, prep: Token) -> Iterator[tuple[str, Token]]:
    """(preposition, noun) for `prep`, joining multi-word prepositions ("on top of", "out of")."""
    word = prep.lower_
    noun = _pobj(kids, prep)
    if noun is not None:
        if noun.lower_ in ("top", "front", "middle", "inside"):
            for sub in kids[noun.i]:
                if sub.dep_ == "prep" and sub.lower_ == "of":
                    inner = _pobj(kids, sub)
                    if inner is not None:
                        yield f"{word} {noun.lower_} of", inner
                        return
        yield word, noun
        return
    for sub in kids[prep.i]:
        if sub.dep_ == "prep":
            inner = _pobj(kids, sub)
            if inner is not None:
                yield f"{word} {sub.lower_}", inner
                return


def _deinflect(word: str) -> list[str]:
    """Candidate base forms of an inflected verb: placed → place, dropped → drop, pours → pour."""
    out = []
    for suffix in ("ing", "ed", "es", "s", "d"):
        if word.endswith(suffix) and len(word) > len(suffix) + 2:
            stem = word[: -len(suffix)]
            out.append(stem)
            if suffix in ("ing", "ed"):
                out.append(stem + "e")
                if len(stem) > 2 and stem[-1] == stem[-2]:
                    out.append(stem[:-1])
    return out


def _with_conjuncts(kids: Kids, tok: Token) -> list[Token]:
    out = [tok]
    for child in kids[tok.i]:
        if child.dep_ == "conj" and child.pos_ in ("NOUN", "PROPN", "PRON", "ADJ"):
            out.extend(_with_conjuncts(kids, child))
    return out
